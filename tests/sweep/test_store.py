"""Output files: CSV/Parquet round trip, atomic chunks, kill -9 and Ctrl-C then --resume."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

import mountopt
from mountopt.model.loading import load_problem_dict
from mountopt.sweep import SweepInterrupted
from mountopt.sweep.store import parts_dir

from ..optimize.small_problems import box_problem, catalog
from .conftest import ROOT, SKID, SKID_CHUNK


def _plain(frame: pd.DataFrame) -> pd.DataFrame:
    """Type-name columns as plain strings (categorical in Parquet, text in CSV)."""
    out = frame.copy()
    for c in out.columns:
        if isinstance(out[c].dtype, pd.CategoricalDtype) or out[c].dtype == object:
            out[c] = out[c].astype(str)
        elif pd.api.types.is_string_dtype(out[c].dtype):
            out[c] = out[c].astype(str)
    return out


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_round_trip_and_no_partial_file(tmp_path, suffix):
    out = tmp_path / f"box{suffix}"
    seen = []

    def progress(done, total):
        seen.append(done)
        assert not out.exists()  # never a partial table at PATH
        assert parts_dir(out).is_dir()

    table = mountopt.sweep(box_problem(), out=out, chunk=10, progress=progress)
    assert seen[-1] == 81 and len(seen) == 9
    assert out.exists() and not parts_dir(out).exists()
    back = pd.read_csv(out) if suffix == ".csv" else pd.read_parquet(out)
    # CSV: whole numbers come back as integers; every value is exact.
    pd.testing.assert_frame_equal(
        _plain(back), _plain(table), check_exact=True, check_dtype=suffix == ".parquet"
    )
    assert list(back["design"]) == list(range(81))


def _interrupt_after(chunks: int):
    calls = {"n": 0}

    def progress(done, total):
        calls["n"] += 1
        if calls["n"] == chunks:
            raise KeyboardInterrupt

    return progress


def test_ctrl_c_keeps_finished_chunks_and_resume_completes(tmp_path):
    out = tmp_path / "box.parquet"
    problem = box_problem()
    with pytest.raises(SweepInterrupted) as stop:
        mountopt.sweep(problem, out=out, chunk=10, progress=_interrupt_after(3))
    assert stop.value.done == 30 and stop.value.parts == parts_dir(out)
    assert not out.exists()
    assert len(list(parts_dir(out).glob("chunk-*.parquet"))) == 3
    # the same folder without --resume is refused; a different problem or chunk too
    with pytest.raises(mountopt.InputError, match="--resume"):
        mountopt.sweep(problem, out=out, chunk=10)
    other = box_problem(objective="cost")
    with pytest.raises(mountopt.InputError, match="different problem"):
        mountopt.sweep(other, out=out, resume=True)
    with pytest.raises(mountopt.InputError, match="options chunk"):
        mountopt.sweep(problem, out=out, resume=True, chunk=20)
    resumed = mountopt.sweep(problem, out=out, resume=True)  # chunk from the manifest
    fresh = mountopt.sweep(problem, chunk=10)
    pd.testing.assert_frame_equal(_plain(resumed), _plain(fresh), check_exact=True)
    assert list(pd.read_parquet(out)["design"]) == list(range(81))
    # resuming a finished file does nothing and returns it
    again = mountopt.sweep(problem, out=out, resume=True)
    pd.testing.assert_frame_equal(_plain(again), _plain(fresh), check_exact=True)


def test_a_corrupt_or_half_written_chunk_is_recomputed(tmp_path):
    out = tmp_path / "box.csv"
    problem = box_problem()
    with pytest.raises(SweepInterrupted):
        mountopt.sweep(problem, out=out, chunk=10, progress=_interrupt_after(4))
    parts = parts_dir(out)
    (parts / ".chunk-00000005.parquet.tmp-123").write_bytes(b"half")
    (parts / "chunk-00000001.parquet").write_bytes(b"garbage")
    table = mountopt.sweep(problem, out=out, resume=True)
    assert list(table["design"]) == list(range(81))
    assert not parts.exists()


def _cli(*args):
    return [sys.executable, "-m", "mountopt.cli", "sweep", *map(str, args)]


def _wait_for_chunks(process, parts, count, timeout=60.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if parts.is_dir() and len(list(parts.glob("chunk-*.parquet"))) >= count:
            return
        if process.poll() is not None:
            pytest.fail(f"the sweep ended before {count} chunks were written")
        time.sleep(0.01)
    pytest.fail("no chunks appeared")


def _foreground_signals() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize("how", ["kill", "interrupt"])
def test_killed_sweep_resumes_to_every_design_exactly_once(tmp_path, how, skid_table):
    out = tmp_path / "skid.parquet"
    limit = 2500
    args = ["--out", out, "--chunk", SKID_CHUNK, "--limit", limit, "--responses", "feasible"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    process = subprocess.Popen(
        _cli(SKID, *args),
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # A foreground command, as a user runs it: a shell without job control starts
        # background jobs (`make test &`) with SIGINT ignored, which every child inherits and
        # Python then keeps; the sweep would rightly not stop on Ctrl-C.
        preexec_fn=_foreground_signals,
    )
    _wait_for_chunks(process, parts_dir(out), 2)
    assert process.poll() is None
    process.send_signal(signal.SIGKILL if how == "kill" else signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    if how == "kill":
        assert process.returncode == -signal.SIGKILL
    else:
        assert process.returncode == 130, stderr
        assert "--resume" in stderr and "Traceback" not in stderr
    assert not out.exists()
    kept = len(list(parts_dir(out).glob("chunk-*.parquet")))
    assert 2 <= kept < limit // SKID_CHUNK
    done = subprocess.run(
        _cli(SKID, *args, "--resume", "--json"),
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    import json

    doc = json.loads(done.stdout)
    assert doc["resumed_designs"] == kept * SKID_CHUNK
    assert doc["evaluated"] == limit - kept * SKID_CHUNK
    table = pd.read_parquet(out)
    ids = table["design"].to_numpy()
    assert len(ids) == limit and np.array_equal(np.sort(ids), np.arange(limit))
    assert not parts_dir(out).exists()
    reference = skid_table.iloc[:limit].reset_index(drop=True)
    pd.testing.assert_frame_equal(_plain(table), _plain(reference), check_exact=True)


def test_same_problem_from_another_working_directory_resumes(tmp_path):
    # The manifest compares content, not file names: a copy of the problem resumes too.
    data = box_problem().model_dump()
    out = tmp_path / "box.parquet"
    with pytest.raises(SweepInterrupted):
        mountopt.sweep(
            load_problem_dict(data, catalog=catalog()),
            out=out,
            chunk=10,
            progress=_interrupt_after(2),
        )
    table = mountopt.sweep(load_problem_dict(data, catalog=catalog()), out=out, resume=True)
    assert len(table) == 81


# -- issue 15, items 4–7 and 9: resumes that cannot mix or trust damaged data ----------------


def _tram_copy(tmp_path):
    """The shipped passive-isolation problem and its spectrum CSV, copied to tmp_path."""
    import shutil

    for name in ("precision-machine-tram.toml", "tram-floor-velocity.csv"):
        shutil.copy(ROOT / "problems" / name, tmp_path / name)
    text = (tmp_path / "precision-machine-tram.toml").read_text()
    (tmp_path / "precision-machine-tram.toml").write_text(
        text.replace('"../catalogs/', f'"{ROOT}/catalogs/')
    )
    return tmp_path / "precision-machine-tram.toml", tmp_path / "tram-floor-velocity.csv"


def test_resume_after_editing_the_spectrum_csv_is_refused(tmp_path):
    # Before: 25 rows of the old spectrum and 600 of the new, exit 0. The manifest now holds
    # the contents (the spectrum's values in the token, and a SHA-256 per file read).
    problem_file, spectrum = _tram_copy(tmp_path)
    out = tmp_path / "tram.parquet"
    with pytest.raises(SweepInterrupted):
        mountopt.sweep(
            mountopt.load_problem(problem_file), out=out, chunk=5, progress=_interrupt_after(2)
        )
    lines = spectrum.read_text().splitlines()
    edited = [
        line if not line[:1].isdigit() else f"{line.split(',')[0]},{float(line.split(',')[1]) * 2}"
        for line in lines
    ]
    spectrum.write_text("\n".join(edited) + "\n")
    with pytest.raises(mountopt.InputError, match=r"floor_excitations\[0\]\.spectrum_file"):
        mountopt.sweep(mountopt.load_problem(problem_file), out=out, resume=True)
    manifest = json.loads((parts_dir(out) / "manifest.json").read_text())
    assert set(manifest["files_sha256"]) >= {
        "problem",
        "catalogs[0]",
        "floor_excitations[0].spectrum_file",
    }


def test_every_byte_corruption_of_a_chunk_is_recomputed(tmp_path):
    # Before: of 18 byte corruptions inside a chunk, 10 gave wrong values with exit 0 and 2
    # an lz4 error on every later --resume. Now each one is caught by the chunk's checksum and
    # the chunk recomputed: the final table equals the uninterrupted one exactly, every time.
    problem = box_problem()
    fresh = _plain(mountopt.sweep(problem, chunk=10))
    out = tmp_path / "box.parquet"
    with pytest.raises(SweepInterrupted):
        mountopt.sweep(problem, out=out, chunk=10, progress=_interrupt_after(3))
    chunk = parts_dir(out) / "chunk-00000001.parquet"
    original = chunk.read_bytes()
    saved = {p.name: p.read_bytes() for p in parts_dir(out).iterdir()}
    offsets = np.unique(np.linspace(0, len(original) - 1, 24).astype(int))
    for offset in offsets:
        # restore the interrupted state, then damage one byte of chunk 1
        for name, data in saved.items():
            (parts_dir(out) / name).write_bytes(data)
        damaged = bytearray(original)
        damaged[offset] ^= 0x5A
        chunk.write_bytes(bytes(damaged))
        table = mountopt.sweep(problem, out=out, resume=True)
        pd.testing.assert_frame_equal(_plain(table), fresh, check_exact=True)
        pd.testing.assert_frame_equal(_plain(pd.read_parquet(out)), fresh, check_exact=True)
        parts_dir(out).mkdir()


def test_a_chunk_damaged_before_final_assembly_is_recomputed(tmp_path, monkeypatch):
    # Damage after the chunk was committed and before the final file is written: the final
    # assembly verifies every checksum and recomputes what fails.
    from mountopt.sweep import store as store_module

    problem = box_problem()
    fresh = _plain(mountopt.sweep(problem, chunk=10))
    out = tmp_path / "box.csv"
    real = store_module.PartStore.write_chunk
    state = {"damaged": False}

    def write_then_damage(self, index, table):
        real(self, index, table)
        if index == 8 and not state["damaged"]:
            state["damaged"] = True
            path = self.chunk_path(2)
            data = bytearray(path.read_bytes())
            data[len(data) // 2] ^= 0xFF
            path.write_bytes(bytes(data))

    monkeypatch.setattr(store_module.PartStore, "write_chunk", write_then_damage)
    table = mountopt.sweep(problem, out=out, chunk=10)
    assert state["damaged"]
    pd.testing.assert_frame_equal(_plain(table), fresh, check_exact=True)
    back = pd.read_csv(out)
    pd.testing.assert_frame_equal(_plain(back), fresh, check_exact=True, check_dtype=False)


@pytest.mark.parametrize(
    ("names", "clash"),
    [
        (["M1", "M2", "M3", "f1_hz"], "f1_hz"),
        (["C", "M2", "M3", "load_C_n"], "load_C_n"),
        (["A", "M2", "M3", "margin_A"], "load_margin_A_n"),
    ],
)
def test_mount_names_that_collide_with_columns_are_refused(names, clash):
    # Before: a column silently lost. Now: exit 2 naming the mount's field and the column.
    problem = box_problem()
    data = problem.model_dump()
    for mount, name in zip(data["mounts"], names, strict=True):
        mount["name"] = name
    clashing = load_problem_dict(data, catalog=catalog())
    with pytest.raises(mountopt.InputError, match=rf"mounts\[3\]\.name.*{clash}"):
        mountopt.sweep(clashing)


def test_a_sweep_that_fails_in_its_first_chunk_leaves_nothing(tmp_path, monkeypatch):
    from mountopt.sweep import executors

    out = tmp_path / "box.parquet"
    problem = box_problem()

    def fail(plan, index):
        raise RuntimeError("worker failed")

    monkeypatch.setattr(executors, "evaluate_chunk", fail)
    with pytest.raises(RuntimeError, match="worker failed"):
        mountopt.sweep(problem, out=out, chunk=10)
    assert not parts_dir(out).exists() and not out.exists()
    monkeypatch.undo()
    table = mountopt.sweep(problem, out=out, chunk=10)  # not refused as "interrupted"
    assert list(table["design"]) == list(range(81))


def test_design_ids_unravel_like_numpy_and_beyond_int64_spaces():
    from mountopt.sweep.table import design_groups

    rng = np.random.default_rng(15)
    for _ in range(2000):  # against numpy.unravel_index where numpy can
        sizes = tuple(int(s) for s in rng.integers(1, 12, rng.integers(1, 8)))
        total = int(np.prod(sizes))
        ids = rng.integers(0, total, 50)
        expected = np.stack(np.unravel_index(ids, sizes), axis=1)
        np.testing.assert_array_equal(design_groups(ids, sizes), expected)
    # 10²⁴ designs (24 groups of 10): exact against Python's integers
    sizes = (10,) * 24
    ids = np.array([0, 1, 12345, 2**62 + 987654321, 2**63 - 1], dtype=np.int64)
    got = design_groups(ids, sizes)
    for row, design in zip(got, ids.tolist(), strict=True):
        digits = [int(c) for c in str(design).zfill(24)]
        assert row.tolist() == digits


def test_a_running_sweep_is_named_in_use_not_interrupted(tmp_path):
    from mountopt.sweep.store import PartStore

    out = tmp_path / "box.parquet"
    problem = box_problem()
    with pytest.raises(SweepInterrupted):
        mountopt.sweep(problem, out=out, chunk=10, progress=_interrupt_after(2))
    running = PartStore(out)
    running.lock()  # another sweep holds the folder
    try:
        for resume in (False, True):
            with pytest.raises(mountopt.InputError, match="in use by a sweep running now") as err:
                mountopt.sweep(problem, out=out, resume=resume)
            assert "delete" not in str(err.value)
    finally:
        running.unlock()


def test_disk_full_keeps_finished_chunks_and_says_resume(tmp_path, monkeypatch):
    import errno

    from mountopt.sweep import store as store_module
    from mountopt.sweep.api import SweepStorageFullError

    problem = box_problem()
    out = tmp_path / "box.parquet"
    real = store_module.PartStore.write_chunk

    def full_at_four(self, index, table):
        if index == 4:
            raise OSError(errno.ENOSPC, "No space left on device")
        real(self, index, table)

    monkeypatch.setattr(store_module.PartStore, "write_chunk", full_at_four)
    with pytest.raises(SweepStorageFullError) as err:
        mountopt.sweep(problem, out=out, chunk=10)
    assert "--resume" in str(err.value) and "kept" in str(err.value)
    assert err.value.done == 40 and not out.exists()
    monkeypatch.undo()
    table = mountopt.sweep(problem, out=out, resume=True)
    assert list(table["design"]) == list(range(81))


def _descendants(pid: int) -> set[int]:
    """Process ids whose parent chain leads to pid (read from /proc)."""
    children: dict[int, list[int]] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as fh:
                ppid = int(fh.read().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        children.setdefault(ppid, []).append(int(entry))
    out, todo = set(), [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            if child not in out:
                out.add(child)
                todo.append(child)
    return out


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="reads /proc")
def test_workers_exit_when_the_sweep_is_killed(tmp_path):
    # Before: kill -9 of a --workers 2 sweep left the fork server, the resource tracker and
    # both workers (about 400 MB) running for good. Now every one of them ends within seconds.
    # --workers 3: this process and two helpers, so four descendants as before.
    out = tmp_path / "skid.parquet"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    args = ["--out", out, "--chunk", SKID_CHUNK, "--limit", 15000, "--workers", 3, "-q"]
    process = subprocess.Popen(
        _cli(SKID, *args), cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    try:
        # fork server, resource tracker and both helpers up; then time for the initializers
        end = time.monotonic() + 120.0
        while len(_descendants(process.pid)) < 4 and time.monotonic() < end:
            assert process.poll() is None
            time.sleep(0.1)
        time.sleep(3.0)
        helpers = _descendants(process.pid)
        assert len(helpers) >= 4
    finally:
        process.kill()
        process.wait(timeout=60)
    end = time.monotonic() + 20.0
    while time.monotonic() < end and any(_alive(p) for p in helpers):
        time.sleep(0.2)
    assert not [p for p in helpers if _alive(p)]
