"""Resumable result files: atomic chunk files in ``PATH.parts/``, assembled into PATH.

Layout of the sidecar folder of an output file ``PATH``::

    PATH.parts/
        manifest.json          what is being swept (written once, atomically)
        lock                   held (flock) by the running sweep
        chunk-00000000.parquet one file per finished chunk, written atomically
        ...
        chunks.sha256          SHA-256 of each committed chunk's bytes, one line per chunk
                               (``sha256sum`` format), appended and fsync'ed after the chunk

A chunk file is written to a temporary name in the same folder, flushed and fsync'ed, then
renamed over its final name (``os.replace``) and the folder fsync'ed: a chunk is either wholly
present or absent, whatever moment the process is killed at. The set of chunk files *is* the
journal. ``--resume`` re-reads the manifest, refuses a different problem or different
options, drops temporary leftovers and computes only the missing chunks. When every chunk is
present the final file is written to a temporary name beside PATH, fsync'ed and renamed to
PATH (so PATH never holds a partial table), then the folder is removed.

A chunk counts as finished only when its bytes match the checksum recorded when it was
committed: on ``--resume`` and again when the final file is assembled, a chunk that is
damaged (a flipped byte anywhere, not only in the footer), truncated or has no checksum line
(killed between the rename and the journal line) is deleted and computed again.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import re
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..model import InputError

if TYPE_CHECKING:
    import pyarrow as pa

__all__ = ["FORMATS", "DamagedChunkError", "PartStore", "output_format", "parts_dir"]

FORMATS = {".csv": "csv", ".parquet": "parquet", ".pq": "parquet"}
_CHUNK = re.compile(r"^chunk-(\d{8})\.parquet$")
_CHECKSUM_LINE = re.compile(r"^([0-9a-f]{64})  (chunk-\d{8}\.parquet)$")
CHECKSUMS = "chunks.sha256"


def output_format(out: Path) -> str:
    """``csv`` or ``parquet`` from the extension of PATH.

    Raises
    ------
    InputError
        For any other extension (field ``--out``).
    """
    fmt = FORMATS.get(out.suffix.lower())
    if fmt is None:
        raise InputError(
            str(out),
            "--out",
            f"unknown output extension {out.suffix or '(none)'!r}; use .csv or .parquet",
        )
    return fmt


def parts_dir(out: Path) -> Path:
    """The sidecar folder of an output file."""
    return out.with_name(out.name + ".parts")


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _atomic_write_bytes(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    with open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    _fsync_dir(path.parent)


class PartStore:
    """The chunk files of one sweep's output.

    Parameters
    ----------
    out : pathlib.Path
        The final output file (``.csv`` or ``.parquet``).
    """

    def __init__(self, out: Path) -> None:
        self.out = Path(out)
        self.format = output_format(self.out)
        self.dir = parts_dir(self.out)
        self._lock_fd: int | None = None

    # -- manifest ----------------------------------------------------------------------------
    @property
    def manifest_path(self) -> Path:
        """The manifest file."""
        return self.dir / "manifest.json"

    def exists(self) -> bool:
        """True when an (interrupted or finished) sweep's folder is there."""
        return self.manifest_path.exists()

    def read_manifest(self) -> dict[str, Any]:
        """The manifest of the sweep in the folder."""
        try:
            return json.loads(self.manifest_path.read_text())
        except (OSError, ValueError) as err:
            raise InputError(
                str(self.manifest_path), "", f"unreadable sweep manifest ({err})"
            ) from None

    def create(self, manifest: dict[str, Any]) -> None:
        """Create the folder and write the manifest (atomically)."""
        self.dir.mkdir(parents=True, exist_ok=True)
        _fsync_dir(self.dir.parent)
        self.lock()
        _atomic_write_bytes(
            self.manifest_path, json.dumps(manifest, indent=1, sort_keys=True).encode()
        )

    def lock(self) -> None:
        """Hold an exclusive lock on the folder for the life of the sweep.

        Raises
        ------
        InputError
            When another running sweep holds it.
        """
        if self._lock_fd is not None:
            return
        fd = os.open(self.dir / "lock", os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise InputError(
                str(self.out), "--out", f"another sweep is writing {self.dir} right now"
            ) from None
        self._lock_fd = fd

    def in_use(self) -> bool:
        """True when another process holds the folder's lock (a sweep running now)."""
        if self._lock_fd is not None:
            return False
        try:
            fd = os.open(self.dir / "lock", os.O_RDWR)
        except OSError:
            return False
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return True
        finally:
            os.close(fd)  # closing releases a lock taken here
        return False

    def unlock(self) -> None:
        """Release the lock."""
        if self._lock_fd is not None:
            with contextlib.suppress(OSError):
                fcntl.flock(self._lock_fd, fcntl.LOCK_UN)
            os.close(self._lock_fd)
            self._lock_fd = None

    # -- chunks ------------------------------------------------------------------------------
    def chunk_path(self, index: int) -> Path:
        """File of a chunk."""
        return self.dir / f"chunk-{index:08d}.parquet"

    def clean_temporaries(self) -> int:
        """Remove half-written files left by a killed run; the number removed."""
        removed = 0
        for p in self.dir.iterdir():
            if p.name.startswith(".") and ".tmp-" in p.name:
                p.unlink(missing_ok=True)
                removed += 1
        for p in self.out.parent.glob(f".{self.out.name}.tmp-*"):
            p.unlink(missing_ok=True)
            removed += 1
        return removed

    @property
    def checksums_path(self) -> Path:
        """The journal of chunk checksums."""
        return self.dir / CHECKSUMS

    def checksums(self) -> dict[str, str]:
        """Chunk file name → SHA-256 recorded at commit (the last line for a name wins).

        A torn last line (a kill while appending) matches no line and is ignored.
        """
        try:
            text = self.checksums_path.read_text(encoding="ascii", errors="replace")
        except FileNotFoundError:
            return {}
        out = {}
        for line in text.splitlines():
            match = _CHECKSUM_LINE.match(line)
            if match:
                out[match.group(2)] = match.group(1)
        return out

    def verified_bytes(self, index: int, recorded: dict[str, str] | None = None) -> bytes | None:
        """A chunk's bytes if they match the recorded checksum, else None."""
        import hashlib

        recorded = self.checksums() if recorded is None else recorded
        path = self.chunk_path(index)
        want = recorded.get(path.name)
        if want is None:
            return None
        try:
            data = path.read_bytes()
        except OSError:
            return None
        return data if hashlib.sha256(data).hexdigest() == want else None

    def finished(self, expected_rows) -> set[int]:
        """Chunks present, intact (checksum) and with the expected rows; others are deleted.

        Parameters
        ----------
        expected_rows : callable
            Chunk index → rows it must hold (None for an index outside the sweep).
        """
        recorded = self.checksums()
        done = set()
        for p in self.dir.iterdir():
            match = _CHUNK.match(p.name)
            if not match:
                continue
            index = int(match.group(1))
            rows = expected_rows(index)
            data = None if rows is None else self.verified_bytes(index, recorded)
            ok = data is not None and _table_rows(data) == rows
            if ok:
                done.add(index)
            else:
                p.unlink(missing_ok=True)
        return done

    def damaged(self, indices) -> list[int]:
        """Of the given chunks, those missing or not matching their checksum now."""
        recorded = self.checksums()
        return [i for i in indices if self.verified_bytes(i, recorded) is None]

    def write_chunk(self, index: int, table: pa.Table) -> None:
        """Write one chunk atomically with its checksum.

        Temporary file and fsync; the SHA-256 of its bytes appended to the journal and
        fsync'ed; rename; fsync of the folder. A chunk without its line (or not matching it)
        is not trusted on resume.
        """
        import hashlib

        import pyarrow as pa
        import pyarrow.parquet as pq

        sink = pa.BufferOutputStream()
        pq.write_table(
            table,
            sink,
            compression="lz4",
            use_dictionary=_dictionary_columns(table),
            write_statistics=False,
        )
        data = sink.getvalue().to_pybytes()
        final = self.chunk_path(index)
        tmp = self.dir / f".{final.name}.tmp-{os.getpid()}"
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        # The checksum is journalled before the rename: a chunk that exists has its line.
        self._record(f"{hashlib.sha256(data).hexdigest()}  {final.name}\n".encode("ascii"))
        os.replace(tmp, final)
        _fsync_dir(self.dir)

    def _record(self, line: bytes) -> None:
        """Append one checksum line to the journal and fsync it."""
        fd = os.open(self.checksums_path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            # A line after a torn one (killed mid-append) must start on a line of its own.
            if os.fstat(fd).st_size and not self._ends_with_newline():
                line = b"\n" + line
            os.write(fd, line)
            os.fsync(fd)
        finally:
            os.close(fd)

    def _ends_with_newline(self) -> bool:
        with open(self.checksums_path, "rb") as fh:
            fh.seek(-1, os.SEEK_END)
            return fh.read(1) == b"\n"

    def read_chunk(self, index: int, columns: list[str] | None = None) -> pa.Table:
        """One chunk's rows, verified against its checksum.

        Raises
        ------
        DamagedChunkError
            When the bytes do not match the checksum recorded at commit.
        """
        data = self.verified_bytes(index)
        if data is None:
            raise DamagedChunkError(index, self.chunk_path(index))
        return _parse_table(data, columns)

    # -- final file --------------------------------------------------------------------------
    def assemble(self, chunks: int, bounds) -> None:
        """Write PATH from the chunks, atomically, checking that each design appears once.

        Parameters
        ----------
        chunks : int
            Number of chunks.
        bounds : callable
            Chunk index → (first design id, stop).

        Raises
        ------
        RuntimeError
            When a chunk is missing or its design ids are not the expected ones.
        """
        import numpy as np
        import pyarrow.parquet as pq

        tmp = self.out.with_name(f".{self.out.name}.tmp-{os.getpid()}")
        writer = None
        try:
            with open(tmp, "wb") as fh:
                for index in range(chunks):
                    table = self.read_chunk(index)
                    start, stop = bounds(index)
                    ids = table.column("design").to_numpy()
                    if len(ids) != stop - start or np.any(ids != np.arange(start, stop)):
                        raise RuntimeError(
                            f"{self.chunk_path(index)}: design ids are not {start}…{stop - 1}"
                        )
                    if self.format == "parquet":
                        if writer is None:
                            writer = pq.ParquetWriter(
                                fh,
                                table.schema,
                                compression="zstd",
                                use_dictionary=_dictionary_columns(table),
                            )
                        writer.write_table(table)
                    else:
                        import pyarrow.csv as pacsv

                        plain = decode_dictionaries(table)
                        if writer is None:
                            writer = pacsv.CSVWriter(fh, plain.schema)
                        writer.write_table(plain)
                if writer is not None:
                    writer.close()
                    writer = None
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, self.out)
            _fsync_dir(self.out.parent)
        finally:
            if writer is not None:
                with contextlib.suppress(Exception):
                    writer.close()
            tmp.unlink(missing_ok=True)

    def remove(self) -> None:
        """Delete the sidecar folder (after the final file is in place)."""
        self.unlock()
        # Chunks first, the manifest last: a folder left half-removed by a crash still says
        # what it was (a later --resume reassembles or recomputes).
        for p in self.dir.iterdir():
            if p.name != "manifest.json":
                p.unlink(missing_ok=True)
        self.manifest_path.unlink(missing_ok=True)
        shutil.rmtree(self.dir, ignore_errors=True)
        with contextlib.suppress(OSError):
            _fsync_dir(self.dir.parent)


class DamagedChunkError(RuntimeError):
    """A chunk file whose bytes no longer match the checksum recorded when it was written."""

    def __init__(self, index: int, path: Path) -> None:
        super().__init__(f"{path}: damaged (its checksum does not match); it is recomputed")
        self.index = index


def _parse_table(data: bytes, columns: list[str] | None = None) -> pa.Table:
    import pyarrow as pa
    import pyarrow.parquet as pq

    return pq.read_table(pa.BufferReader(data), columns=columns)


def _table_rows(data: bytes) -> int | None:
    """Rows of a Parquet chunk held in memory, or None when it cannot be parsed."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        return pq.read_metadata(pa.BufferReader(data)).num_rows
    except Exception:
        return None


def _dictionary_columns(table: pa.Table) -> list[str]:
    """The type-name columns: dictionary-encoded in Parquet (floats are not: 10× faster)."""
    import pyarrow as pa

    return [f.name for f in table.schema if pa.types.is_dictionary(f.type)]


def decode_dictionaries(table: pa.Table) -> pa.Table:
    """The table with dictionary-encoded (type name) columns as plain strings."""
    import pyarrow as pa

    arrays = []
    for col in table.columns:
        if pa.types.is_dictionary(col.type):
            col = col.cast(pa.string())
        arrays.append(col)
    return pa.table(arrays, names=table.column_names)


def iter_file_batches(path: Path, columns: list[str] | None = None) -> Iterator[pa.Table]:
    """Read an output file (CSV or Parquet) in bounded pieces, only the given columns."""
    import pyarrow as pa

    fmt = output_format(path)
    if fmt == "parquet":
        import pyarrow.parquet as pq

        pf = pq.ParquetFile(path)
        for batch in pf.iter_batches(columns=columns, batch_size=65536):
            yield pa.Table.from_batches([batch])
    else:
        import pyarrow.csv as pacsv

        convert = pacsv.ConvertOptions(include_columns=columns)
        reader = pacsv.open_csv(
            path, convert_options=convert, read_options=pacsv.ReadOptions(block_size=1 << 22)
        )
        for batch in reader:
            yield pa.Table.from_batches([batch])
