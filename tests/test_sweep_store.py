"""The sweep store (docs/reliability.md): what is deleted, locking, damaged and stale files,
interrupts, a full or read-only disk, scheduler files, resuming a finished cube."""

from __future__ import annotations

import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import time
import warnings
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

import railride
import railride.sweep as sweep_module
from railride.cli import main
from railride.errors import InputError, RailrideError
from railride.sweep import (
    SweepInterrupted,
    SweepSpec,
    SweepStoreWarning,
    parse_range,
    run_sweep,
)
from railride.track import paper_track

SAME_RTOL = 1e-12  # the same arithmetic in another order (blocks, threads, a resumed run)
RAILRIDE = str(Path(sys.executable).with_name("railride"))
#: Small CLI cube: 2 x 2 x 2 designs, about 0.3 s after start-up.
SMALL = ["--speed-kmh", "80:160:2", "--zeta-primary", "0.2:0.3:2", "--zeta-secondary",
         "0.1:0.2:2"]


def _spec(**kw) -> SweepSpec:
    args = {
        "vehicle": railride.paper_vehicle(),
        "speed_kmh": parse_range("60:220:3"),
        "zeta_primary": parse_range("0.15:0.45:3"),
        "zeta_secondary": parse_range("0.06:0.3:4"),
        "x": np.array([0.0, 9.6]),
        "band": railride.Band(wavelength_min=1.5),
        "track": paper_track(),
    }
    args.update(kw)
    return SweepSpec(**args)


@pytest.fixture(scope="module")
def serial() -> xr.Dataset:
    """The reference cube, in memory (12 designs)."""
    return run_sweep(_spec(), block=2, workers=1)


class _Killed(RuntimeError):
    pass


def _kill_after(n: int):
    def progress(done: int, total: int) -> None:
        if done == n:
            raise _Killed

    return progress


def _count_blocks(monkeypatch) -> list:
    """Record the designs of every block computed from now on."""
    calls: list = []
    original = sweep_module.sweep_block
    monkeypatch.setattr(sweep_module, "sweep_block",
                        lambda spec, designs: calls.append(list(designs)) or original(spec,
                                                                                      designs))
    return calls


def _snapshot(directory: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(directory.iterdir()) if p.is_file()}


def _assert_same(ds: xr.Dataset, ref: xr.Dataset) -> None:
    for name in ("rms_m_s2", "bogie_pitch_rms_m_s2", "awb_rms_m_s2"):
        np.testing.assert_allclose(ds[name].values, ref[name].values, rtol=SAME_RTOL)


def _no_store_files(directory: Path, out: Path) -> None:
    """Neither the result, nor its lock, parts directory or a temporary file is left."""
    names = [p.name for p in directory.iterdir()]
    assert out.name not in names
    assert not [n for n in names if n.startswith(out.name) or n.startswith(f".{out.name}")], names


# --------------------------------------------------------------------------- deletion


def test_symlinked_parts_directory_is_refused_and_its_target_untouched(tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    key = _spec().fingerprint()
    (elsewhere / "results.npz").write_bytes(b"someone's data")
    (elsewhere / f"{key}-b2-0.npz").write_bytes(b"named like a part")  # even this survives
    before = _snapshot(elsewhere)
    out = tmp_path / "run" / "cube.nc"
    out.parent.mkdir()
    Path(f"{out}.parts").symlink_to(elsewhere, target_is_directory=True)
    for resume in (False, True):
        with pytest.raises(InputError, match="symbolic link") as info:
            run_sweep(_spec(), out, block=2, resume=resume)
        assert f"{out}.parts" in str(info.value)
        assert _snapshot(elsewhere) == before
        assert sorted(p.name for p in out.parent.iterdir()) == ["cube.nc.parts"]  # no lock


def test_foreign_files_are_left_untouched_and_the_run_succeeds(tmp_path, serial):
    out = tmp_path / "cube.nc"
    parts = Path(f"{out}.parts")
    parts.mkdir()
    key = _spec().fingerprint()
    (parts / "notes.txt").write_text("mine")
    (parts / "data.npz").write_bytes(b"not railride's")
    (parts / f".{key}-0.npz.part").write_bytes(b"an older version's temporary file")
    (parts / "0123456789abcdef-b2-0.npz").write_bytes(b"a part of another sweep")
    (parts / f"{key}-b2-0.npz.bak").write_bytes(b"close to the pattern, not on it")
    (parts / "sub").mkdir()
    (parts / "sub" / f"{key}-b2-1.npz").write_bytes(b"in a subdirectory")
    (parts / f".{key}-b2-0.npz.1.0badf00d.tmp").mkdir()  # a temporary name, not a file
    os.mkfifo(parts / "pipe.npz")
    before = _snapshot(parts)
    for resume in (False, True):
        with pytest.warns(SweepStoreWarning, match=r"holds 8 file\(s\) that are not parts"):
            ds = run_sweep(_spec(), out, block=2, resume=resume)
        _assert_same(ds, serial)
        assert _snapshot(parts) == before  # every foreign file, byte for byte
        assert (parts / "sub" / f"{key}-b2-1.npz").read_bytes() == b"in a subdirectory"
        assert not Path(f"{out}.lock").exists()
        assert (parts / "pipe.npz").is_fifo()
        assert (parts / f".{key}-b2-0.npz.1.0badf00d.tmp").is_dir()
        out.unlink()  # else the resume would return the finished cube at once


def test_a_non_file_named_like_a_part_is_refused(tmp_path):
    out = tmp_path / "cube.nc"
    parts = Path(f"{out}.parts")
    parts.mkdir()
    fifo = parts / f"{_spec().fingerprint()}-b2-1.npz"
    os.mkfifo(fifo)  # reading it would block for ever
    for resume in (False, True):
        with pytest.raises(InputError, match="not a regular file") as info:
            run_sweep(_spec(), out, block=2, resume=resume)
        assert str(fifo) in str(info.value)
        assert fifo.is_fifo() and sorted(p.name for p in tmp_path.iterdir()) == [
            "cube.nc.parts"]


def test_only_this_sweeps_parts_are_removed_at_the_end(tmp_path, serial):
    out = tmp_path / "cube.nc"
    other = _spec(zeta_secondary=parse_range("0.1:0.4:4"))
    with pytest.raises(_Killed):
        run_sweep(other, out, block=2, progress=_kill_after(2))
    theirs = _snapshot(Path(f"{out}.parts"))
    assert len(theirs) == 2
    with pytest.warns(SweepStoreWarning, match="not parts of this sweep"):
        ds = run_sweep(_spec(), out, block=2)
    _assert_same(ds, serial)
    assert _snapshot(Path(f"{out}.parts")) == theirs
    ds = run_sweep(other, out, block=2, resume=True)  # the other sweep still resumes
    assert not Path(f"{out}.parts").exists()


# --------------------------------------------------------------------------- locking


def test_a_second_writer_fails_at_once_naming_the_path(tmp_path, serial):
    out = tmp_path / "cube.nc"
    parts = Path(f"{out}.parts")
    seen: dict = {}

    def second_writer(done: int, total: int) -> None:
        if done != 2:
            return
        before = _snapshot(parts)
        t0 = time.perf_counter()
        with pytest.raises(RailrideError, match="another sweep is writing it") as info:
            run_sweep(_spec(zeta_primary=parse_range("0.2:0.3:2")), out, block=2)
        seen["library_s"] = time.perf_counter() - t0
        seen["message"] = str(info.value)
        t0 = time.perf_counter()
        r = CliRunner().invoke(main, ["sweep", *SMALL, "--out", str(out)])
        seen["cli_s"] = time.perf_counter() - t0
        seen["cli"] = (r.exit_code, r.output)
        seen["parts_unchanged"] = _snapshot(parts) == before

    ds = run_sweep(_spec(), out, block=2, progress=second_writer)
    assert seen["library_s"] < 1.0
    assert str(out) in seen["message"] and f"{out}.lock" in seen["message"]
    code, output = seen["cli"]
    assert code == 1 and "another sweep is writing it" in output and str(out) in output
    assert "Traceback" not in output
    assert seen["cli_s"] < 5.0  # parsing and the quadrature level, then refused at once
    assert seen["parts_unchanged"]
    _assert_same(ds, serial)
    _assert_same(xr.load_dataset(out, engine="h5netcdf"), serial)
    assert not Path(f"{out}.lock").exists()


def test_a_foreign_or_symlinked_lock_file_is_refused_and_left(tmp_path):
    out = tmp_path / "cube.nc"
    lock = Path(f"{out}.lock")
    lock.write_text("someone else's file")
    with pytest.raises(RailrideError, match="not a railride lock file"):
        run_sweep(_spec(), out, block=2)
    assert lock.read_text() == "someone else's file"
    lock.unlink()
    target = tmp_path / "target"
    target.write_text("keep")
    lock.symlink_to(target)
    with pytest.raises(RailrideError, match=str(lock)):
        run_sweep(_spec(), out, block=2)
    assert target.read_text() == "keep" and lock.is_symlink()
    assert not out.exists() and not Path(f"{out}.parts").exists()


def test_a_stale_empty_lock_file_of_a_killed_run_does_not_block(tmp_path, serial):
    out = tmp_path / "cube.nc"
    Path(f"{out}.lock").touch()  # what a SIGKILLed sweep leaves: an empty, unlocked file
    _assert_same(run_sweep(_spec(), out, block=4), serial)
    assert not Path(f"{out}.lock").exists()


# --------------------------------------------------------------------------- damaged files


def _truncate(p: Path) -> None:
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])


def _garbage(p: Path) -> None:
    p.write_bytes(b"\x00garbage" * 100)


def _empty(p: Path) -> None:
    p.write_bytes(b"")


def _wrong_shape(p: Path) -> None:
    np.savez(p, ms=np.ones((2, 3, 1)), ms_bogie_pitch=np.ones((2, 3)), ms_wb=np.ones((2, 3, 1)))


def _not_finite(p: Path) -> None:
    with np.load(p) as data:
        arrays = {k: data[k] for k in data.files}
    arrays["ms"][0, 0, 0] = np.nan
    np.savez(p, **arrays)


@pytest.mark.parametrize("damage", [_truncate, _garbage, _empty, _wrong_shape, _not_finite],
                         ids=lambda f: f.__name__.strip("_"))
def test_a_damaged_part_is_recomputed_with_a_warning(tmp_path, serial, monkeypatch, damage):
    out = tmp_path / "cube.nc"
    with pytest.raises(_Killed):
        run_sweep(_spec(), out, block=2, progress=_kill_after(3))
    parts = sorted(Path(f"{out}.parts").glob("*.npz"))
    assert len(parts) == 3
    damage(parts[1])
    calls = _count_blocks(monkeypatch)
    with pytest.warns(SweepStoreWarning, match="damaged part") as record:
        ds = run_sweep(_spec(), out, block=2, resume=True)
    assert len([w for w in record if "damaged part" in str(w.message)]) == 1
    assert str(parts[1]) in str(record[0].message)
    assert len(calls) == 6 - 3 + 1  # the missing blocks and the damaged one
    _assert_same(ds, serial)


def test_cli_damaged_part_one_warning_line(tmp_path):
    out = tmp_path / "cube.nc"
    args = ["sweep", *SMALL, "--out", str(out), "--block", "1", "--workers", "1"]
    r = CliRunner().invoke(main, args)
    assert r.exit_code == 0, r.output
    ref = xr.load_dataset(out, engine="h5netcdf")
    out.unlink()
    parts = Path(f"{out}.parts")
    parts.mkdir()
    damaged = parts / f"{ref.attrs['fingerprint']}-b1-2.npz"
    np.savez(damaged, ms=np.ones((1, 2, 1)))
    _truncate(damaged)
    r = CliRunner().invoke(main, [*args, "--resume"])
    assert r.exit_code == 0, r.output
    lines = [line for line in r.output.splitlines() if "damaged part" in line]
    assert len(lines) == 1 and lines[0].startswith("warning:"), r.output
    assert "Traceback" not in r.output
    _assert_same(xr.load_dataset(out, engine="h5netcdf"), ref)


def test_stale_temporary_files_are_ignored_and_cleaned(tmp_path, serial):
    out = tmp_path / "cube.nc"
    key = _spec().fingerprint()
    parts = Path(f"{out}.parts")
    parts.mkdir()
    stale = [parts / f".{key}-b2-0.npz.99999.0badf00d.tmp",
             parts / ".0123456789abcdef-b5-3.npz.1.deadbeef.tmp",
             tmp_path / ".cube.nc.99999.0badf00d.tmp"]
    for p in stale:
        p.write_bytes(b"half a file")
    (tmp_path / "unrelated.tmp").write_text("stays")
    with warnings.catch_warnings():
        warnings.simplefilter("error", SweepStoreWarning)  # nothing foreign: no warning
        ds = run_sweep(_spec(), out, block=2, resume=True)
    _assert_same(ds, serial)
    assert not any(p.exists() for p in stale)
    assert not parts.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cube.nc", "unrelated.tmp"]


# --------------------------------------------------------------------------- resume


def test_resume_of_a_finished_cube_returns_it_without_computing(tmp_path, serial,
                                                               monkeypatch):
    out = tmp_path / "cube.nc"
    run_sweep(_spec(), out, block=2)
    mtime = out.stat().st_mtime_ns
    calls = _count_blocks(monkeypatch)
    t0 = time.perf_counter()
    ds = run_sweep(_spec(), out, block=2, resume=True)
    assert time.perf_counter() - t0 < 1.0
    assert calls == []
    _assert_same(ds, serial)
    assert out.stat().st_mtime_ns == mtime  # not rewritten
    # another sweep's file, or a damaged one, is not taken for this sweep's result
    other = _spec(zeta_primary=parse_range("0.15:0.45:2"))
    run_sweep(other, out, block=2, resume=True)
    assert len(calls) == 4
    _truncate(out)
    ds = run_sweep(other, out, block=2, resume=True)
    assert len(calls) == 8
    assert xr.load_dataset(out, engine="h5netcdf").attrs["fingerprint"] == other.fingerprint()


def test_cli_resume_of_a_finished_cube_reads_it(tmp_path, monkeypatch):
    out = tmp_path / "cube.nc"
    first = CliRunner().invoke(main, ["sweep", *SMALL, "--out", str(out), "--json"])
    assert first.exit_code == 0, first.output
    mtime = out.stat().st_mtime_ns
    calls = _count_blocks(monkeypatch)
    again = CliRunner().invoke(main, ["sweep", *SMALL, "--out", str(out), "--resume",
                                      "--json"])
    assert again.exit_code == 0, again.output
    # only the quadrature-level probe (design 0, fingerprint of the sweep), no block
    assert all(c == [0] for c in calls) and out.stat().st_mtime_ns == mtime
    a, b = json.loads(first.output), json.loads(again.output)
    assert (a["rms_m_s2_min"], a["rms_m_s2_max"]) == (b["rms_m_s2_min"], b["rms_m_s2_max"])


def test_resume_with_another_block_size_recomputes_with_a_warning(tmp_path, serial,
                                                                  monkeypatch):
    out = tmp_path / "cube.nc"
    with pytest.raises(_Killed):
        run_sweep(_spec(), out, block=2, progress=_kill_after(2))
    calls = _count_blocks(monkeypatch)
    with pytest.warns(SweepStoreWarning, match="another block size than 3"):
        ds = run_sweep(_spec(), out, block=3, resume=True)
    assert len(calls) == 4  # 12 designs in blocks of 3, none reused
    _assert_same(ds, serial)


# --------------------------------------------------------------------------- interrupts


def test_interrupt_with_threads_cancels_queued_blocks(tmp_path, monkeypatch):
    out = tmp_path / "cube.nc"
    spec = _spec(zeta_primary=parse_range("0.15:0.45:8"), zeta_secondary=parse_range(
        "0.06:0.3:8"))
    calls = _count_blocks(monkeypatch)

    def interrupt(done: int, total: int) -> None:
        raise KeyboardInterrupt

    with pytest.raises(SweepInterrupted) as info:
        run_sweep(spec, out, block=1, workers=2, progress=interrupt)
    assert info.value.done == 1 and info.value.total == 64
    assert info.value.parts == Path(f"{out}.parts")
    time.sleep(0.3)  # the blocks that were running end; the queued ones never start
    assert len(calls) <= 8, len(calls)  # of 64; a `with` pool would have run them all
    kept = [p.name for p in Path(f"{out}.parts").iterdir()]
    assert len(kept) == 1 and sweep_module._PART.fullmatch(kept[0]), kept
    assert not out.exists() and not Path(f"{out}.lock").exists()
    resumed = run_sweep(spec, out, block=1, workers=2, resume=True)
    _assert_same(resumed, run_sweep(spec, block=8, workers=1))


#: The Ctrl-C cube: 91 x 91 designs at 40 speeds in 166 blocks of 50, about 11 s on 2
#: threads (blocks smaller than the default, so that the sweep is stopped well inside).
BIG = ["--speed-kmh", "40:240:40", "--zeta-primary", "0.1:0.55:91", "--zeta-secondary",
       "0.05:0.5:91", "--x", "0", "--x", "9.6", "--block", "50"]


def test_ctrl_c_with_workers_exits_at_once_and_resume_gives_the_same_cube(tmp_path):
    out = tmp_path / "cube.nc"
    parts = Path(f"{out}.parts")
    argv = [RAILRIDE, "sweep", *BIG, "--out", str(out), "--workers", "2"]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while not (parts.is_dir() and any(parts.glob("*.npz"))):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline
            time.sleep(0.02)
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
        seconds = time.monotonic() - t0
    finally:
        proc.kill()
        proc.wait()
    assert seconds < 3.0, seconds
    assert proc.returncode == 130, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "--resume" in lines[0] and str(parts) in lines[0], err
    kept = sorted(p.name for p in parts.iterdir())
    assert 1 <= len(kept) < 166 and all(n.endswith(".npz") for n in kept)  # no temp file
    assert not out.exists() and not Path(f"{out}.lock").exists()

    r = subprocess.run([*argv, "--resume", "--json"], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    assert not parts.exists()
    # an uninterrupted sweep of every 10th design: the same speeds, band and least damped
    # design (hence the same quadrature level and nodes)
    sub = tmp_path / "sub.nc"
    small = [*BIG[:2], "--zeta-primary", "0.1:0.55:10", "--zeta-secondary", "0.05:0.5:10",
             *BIG[6:10]]
    r = subprocess.run([RAILRIDE, "sweep", *small, "--out", str(sub), "--json"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    cube, ref = xr.load_dataset(out, engine="h5netcdf"), xr.load_dataset(sub, engine="h5netcdf")
    assert cube.attrs["quadrature_level"] == ref.attrs["quadrature_level"]
    every = slice(None, None, 10)
    np.testing.assert_allclose(cube.zeta_primary.values[every], ref.zeta_primary.values,
                               rtol=1e-15)
    for name in ("rms_m_s2", "bogie_pitch_rms_m_s2", "awb_rms_m_s2"):
        np.testing.assert_allclose(cube[name].values[:, every, every], ref[name].values,
                                   rtol=SAME_RTOL)


# --------------------------------------------------------------------------- disk


@contextmanager
def _tmpfs(path: Path, options: str):
    """Mount a tmpfs at ``path`` (root only), or skip."""
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a tmpfs needs root")
    path.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs: {r.stderr.strip()}")
    try:
        yield path
    finally:
        subprocess.run(["umount", "-l", str(path)], check=False)


def test_full_disk_tmpfs_clear_error_and_nothing_partial(tmp_path, serial):
    with _tmpfs(tmp_path / "disk", "size=256k") as disk:
        # too small from the start: refused before computing, in a separate process (the
        # old failure mode was a segmentation fault)
        out = disk / "big.nc"
        r = subprocess.run([RAILRIDE, "sweep", "--speed-kmh", "60:220:10", "--zeta-primary",
                            "0.15:0.45:20", "--zeta-secondary", "0.06:0.3:20", "--x", "0",
                            "--x", "9.6", "--x", "-9.6", "--out", str(out)],
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 1, (r.returncode, r.stderr)
        assert str(out) in r.stderr and "not enough free space" in r.stderr
        assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
        assert list(disk.iterdir()) == []
        # the disk fills up while the sweep runs: the blocks stay, no partial file
        out = disk / "cube.nc"
        filler = disk / "filler"

        def fill(done: int, total: int) -> None:
            if done == total:
                with open(filler, "wb", buffering=0) as fh:
                    try:
                        while True:
                            fh.write(b"\0" * 4096)
                    except OSError as err:
                        assert err.errno == errno.ENOSPC

        with pytest.raises(RailrideError, match="not enough free space") as info:
            run_sweep(_spec(), out, block=2, progress=fill)
        assert str(out) in str(info.value) and ".tmp" not in str(info.value)
        assert sorted(p.name for p in disk.iterdir()) == ["cube.nc.parts", "filler"]
        assert len(list(Path(f"{out}.parts").glob("*.npz"))) == 6
        filler.unlink()
        _assert_same(run_sweep(_spec(), out, block=2, resume=True), serial)
        assert sorted(p.name for p in disk.iterdir()) == ["cube.nc"]


def _enospc_writer(fd: int, data) -> None:
    os.write(fd, bytes(memoryview(data).cast("B")[: len(data) // 2]))
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def _netcdf_to_bytes() -> bool:
    """xarray serialises h5netcdf to bytes (not 2025.6 or earlier: a file is written then)."""
    import xarray as xr

    try:
        xr.Dataset().to_netcdf(engine="h5netcdf")
    except ValueError:
        return False
    return True


@pytest.mark.skipif(not _netcdf_to_bytes(),
                    reason="the in-memory route needs an xarray after 2025.6")
def test_full_disk_patched_writer_keeps_the_old_file_and_the_blocks(tmp_path, serial,
                                                                   monkeypatch):
    out = tmp_path / "cube.nc"
    other = _spec(zeta_primary=parse_range("0.15:0.45:2"))
    run_sweep(other, out, block=2)
    old = out.read_bytes()
    monkeypatch.setattr(sweep_module, "_write_all", _enospc_writer)
    with pytest.raises(RailrideError, match="No space left on device") as info:
        run_sweep(_spec(), out, block=2)
    assert str(out) in str(info.value) and ".tmp" not in str(info.value)
    assert out.read_bytes() == old  # the earlier result, whole
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cube.nc", "cube.nc.parts"]
    cli_out = tmp_path / "cli" / "cube.nc"
    r = CliRunner().invoke(main, ["sweep", *SMALL, "--out", str(cli_out)])
    assert r.exit_code == 1
    assert r.output.startswith(f"Error: cannot write {cli_out}: No space left on device")
    assert "Traceback" not in r.output and len(r.output.strip().splitlines()) == 1
    assert sorted(p.name for p in cli_out.parent.iterdir()) == ["cube.nc.parts"]
    monkeypatch.undo()
    calls = _count_blocks(monkeypatch)
    _assert_same(run_sweep(_spec(), out, block=2, resume=True), serial)
    assert calls == []  # the blocks were kept


@pytest.mark.skipif(not _netcdf_to_bytes(),
                    reason="the in-memory route needs an xarray after 2025.6")
def test_a_failed_write_lets_go_of_the_in_memory_file(tmp_path, monkeypatch):
    """A write that fails (no space while writing, or too little before) lets go of
    xarray's in-memory file at once: when the errors kept by the caller are collected,
    nothing is printed (Python 3.13 printed a BufferError for each, of the BytesIO freed
    before the view of it)."""
    import gc
    from collections import namedtuple

    seen: list[str] = []
    monkeypatch.setattr(sys, "unraisablehook", lambda u: seen.append(repr(u.exc_value)))
    errors = []
    with monkeypatch.context() as m:
        m.setattr(sweep_module, "_write_all", _enospc_writer)
        for i in range(2):
            with pytest.raises(RailrideError, match="No space left on device") as info:
                run_sweep(_spec(), tmp_path / f"cube{i}.nc", block=6)
            errors.append(info)
    # room for the sweep's blocks, then none for the file
    usage = namedtuple("usage", "total used free")
    free = iter([10**12])
    monkeypatch.setattr(sweep_module.shutil, "disk_usage",
                        lambda p: usage(10**12, 0, next(free, 10)))
    with pytest.raises(RailrideError, match=r"free space .* 0\.0 KiB free.*kept in") as info:
        run_sweep(_spec(), tmp_path / "cube2.nc", block=6)
    errors.append(info)
    cycle: list[object] = [errors]
    cycle.append(cycle)
    del errors, cycle, info
    gc.collect()
    assert seen == []


@pytest.mark.parametrize("error", [OSError(errno.EIO, "Input/output error"),
                                   RuntimeError("HDF5 error")], ids=["OSError", "h5py"])
def test_netcdf_encoding_errors_name_the_path(tmp_path, monkeypatch, error):
    out = tmp_path / "cube.nc"

    def fail(self, *args, **kwargs):
        raise error

    monkeypatch.setattr(xr.Dataset, "to_netcdf", fail)
    with pytest.raises(RailrideError, match=f"cannot write {out}") as info:
        run_sweep(_spec(), out, block=6)
    assert str(error.args[-1]) in str(info.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cube.nc.parts"]


def test_read_only_directory_names_the_users_path(tmp_path):
    if os.geteuid() == 0:
        ctx = _tmpfs(tmp_path / "ro", "ro,size=64k")
    else:
        (tmp_path / "ro").mkdir()
        (tmp_path / "ro").chmod(0o555)
        ctx = _nothing(tmp_path / "ro")
    with ctx as directory:
        out = directory / "cube.nc"
        r = CliRunner().invoke(main, ["sweep", *SMALL, "--out", str(out)])
        assert r.exit_code == 1
        assert r.output.startswith(f"Error: cannot write {out}: ")
        assert ".tmp" not in r.output and "Traceback" not in r.output
        assert list(directory.iterdir()) == []


@contextmanager
def _nothing(path: Path):
    yield path


# --------------------------------------------------------------------------- scheduler


@pytest.mark.parametrize(("content", "needle"),
                         [(None, "no such scheduler file"),
                          ("garbage\n", "is not a Dask scheduler file")],
                         ids=["missing", "garbage"])
def test_bad_scheduler_file_one_line_at_once_nothing_written(tmp_path, content, needle):
    sched = tmp_path / "scheduler.json"
    if content is not None:
        sched.write_text(content)
    out = tmp_path / "sub" / "cube.nc"
    t0 = time.monotonic()
    r = subprocess.run([RAILRIDE, "sweep", *SMALL, "--out", str(out), "--scheduler",
                        str(sched)], capture_output=True, text=True, timeout=15)
    assert time.monotonic() - t0 < 15
    assert r.returncode == 1, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and str(sched) in lines[0], r.stderr
    assert "Traceback" not in r.stderr and r.stdout == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ([] if content is None
                                                          else ["scheduler.json"])


@pytest.mark.parametrize("content", [b'{"type": "Scheduler"}', b'["tcp://a:1"]',
                                     b'{"address": 8786}', b"\xff\xfe\x00", b""],
                         ids=["no-address", "list", "number", "binary", "empty"])
def test_scheduler_file_without_an_address_is_refused(tmp_path, content):
    sched = tmp_path / "scheduler.json"
    sched.write_bytes(content)
    out = tmp_path / "sub" / "cube.nc"
    with pytest.raises(InputError, match="is not a Dask scheduler file") as info:
        run_sweep(_spec(), out, scheduler=str(sched))
    assert str(sched) in str(info.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scheduler.json"]


def test_scheduler_file_with_an_address_is_used(tmp_path, serial):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        sched = tmp_path / "scheduler.json"
        sched.write_text(json.dumps({"address": cluster.scheduler_address}))
        ds = run_sweep(_spec(), tmp_path / "cube.nc", block=6, scheduler=str(sched))
    _assert_same(ds, serial)
