"""TensorBoard event files for runs, written without TensorFlow or tensorboard installed.

:func:`write_events` turns a run's ``metrics.jsonl`` (CleanRL metric names:
``charts/episodic_return``, ``charts/SPS``, ``losses/approx_kl``, ...) into one
``events.out.tfevents.<time>.<host>.interplay`` file beside it, with every numeric metric as a
scalar at step ``charts/global_step`` (else ``iteration``). ``interplay.train`` calls it at the
end of every run; ``tensorboard --logdir runs`` then shows the runs. For runs of the Rust CLI
call ``python -m interplay.tensorboard runs/`` (every run directory below it).

The format: records of ``uint64 length, uint32 masked CRC-32C of the length, Event protobuf,
uint32 masked CRC-32C of the data``; the first event carries ``file_version = "brain.Event:2"``.
"""

from __future__ import annotations

import json
import math
import socket
import struct
import sys
from pathlib import Path
from typing import Dict, Iterable, List, Tuple, Union

PathLike = Union[str, Path]

_TABLE = []
for _n in range(256):
    _c = _n
    for _ in range(8):
        _c = (_c >> 1) ^ 0x82F63B78 if _c & 1 else _c >> 1
    _TABLE.append(_c)


def _crc32c(data: bytes) -> int:
    crc = 0xFFFFFFFF
    for b in data:
        crc = _TABLE[(crc ^ b) & 0xFF] ^ (crc >> 8)
    return crc ^ 0xFFFFFFFF


def _masked_crc(data: bytes) -> int:
    crc = _crc32c(data)
    return (((crc >> 15) | (crc << 17)) + 0xA282EAD8) & 0xFFFFFFFF


def _varint(n: int) -> bytes:
    n &= (1 << 64) - 1
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        if n:
            out.append(b | 0x80)
        else:
            out.append(b)
            return bytes(out)


def _field_bytes(number: int, payload: bytes) -> bytes:
    return _varint((number << 3) | 2) + _varint(len(payload)) + payload


def _event(wall_time: float, step: int = 0, file_version: str = "", scalars: Iterable[Tuple[str, float]] = ()) -> bytes:
    out = bytearray(_varint((1 << 3) | 1) + struct.pack("<d", wall_time))
    if step:
        out += _varint(2 << 3) + _varint(int(step))
    if file_version:
        out += _field_bytes(3, file_version.encode())
    values = b"".join(
        _field_bytes(1, _field_bytes(1, tag.encode()) + _varint((2 << 3) | 5) + struct.pack("<f", value))
        for tag, value in scalars
    )
    if values:
        out += _field_bytes(5, values)
    return bytes(out)


def _record(data: bytes) -> bytes:
    header = struct.pack("<Q", len(data))
    return header + struct.pack("<I", _masked_crc(header)) + data + struct.pack("<I", _masked_crc(data))


def write_events(run_dir: PathLike) -> Path:
    """Writes (or rewrites) the event file of one run directory from its ``metrics.jsonl``;
    returns its path. Raises ``FileNotFoundError`` naming the file if there is none, and
    ``ValueError`` naming the line of a row that is not JSON."""
    run = Path(run_dir)
    metrics = run / "metrics.jsonl"
    if not metrics.is_file():
        raise FileNotFoundError(f"{metrics}: no metrics.jsonl in this run directory")
    try:
        wall = metrics.stat().st_mtime
    except OSError:
        wall = 0.0
    records = [_record(_event(wall, file_version="brain.Event:2"))]
    with metrics.open(encoding="utf-8") as f:
        for line_no, line in enumerate(f, 1):
            if not line.strip():
                continue
            try:
                row = json.loads(line)
            except json.JSONDecodeError as e:
                raise ValueError(f"{metrics}:{line_no}: not a JSON object ({e})") from None
            step = row.get("charts/global_step", row.get("iteration", line_no))
            scalars = [
                (k, float(v))
                for k, v in row.items()
                if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(float(v))
            ]
            records.append(_record(_event(wall, step=int(step), scalars=scalars)))
    for old in run.glob("events.out.tfevents.*.interplay"):
        old.unlink()
    path = run / f"events.out.tfevents.{int(wall)}.{socket.gethostname() or 'host'}.interplay"
    tmp = path.with_suffix(".tmp")
    tmp.write_bytes(b"".join(records))
    tmp.replace(path)
    return path


def write_all(root: PathLike) -> List[Path]:
    """:func:`write_events` for every run directory (a folder with ``metrics.jsonl``) under
    ``root``."""
    return [write_events(m.parent) for m in sorted(Path(root).rglob("metrics.jsonl"))]


def _read_varint(data: bytes, pos: int) -> Tuple[int, int]:
    shift = result = 0
    while True:
        b = data[pos]
        pos += 1
        result |= (b & 0x7F) << shift
        shift += 7
        if not b & 0x80:
            return result, pos


def _fields(data: bytes):
    pos = 0
    while pos < len(data):
        key, pos = _read_varint(data, pos)
        number, wire = key >> 3, key & 7
        if wire == 0:
            value, pos = _read_varint(data, pos)
        elif wire == 1:
            value, pos = data[pos : pos + 8], pos + 8
        elif wire == 5:
            value, pos = data[pos : pos + 4], pos + 4
        elif wire == 2:
            n, pos = _read_varint(data, pos)
            value, pos = data[pos : pos + n], pos + n
        else:
            raise ValueError(f"unsupported protobuf wire type {wire}")
        yield number, value


def read_scalars(path: PathLike) -> Dict[str, List[Tuple[int, float]]]:
    """``{tag: [(step, value), ...]}`` of an event file (a small reader for checks)."""
    data, pos, out = Path(path).read_bytes(), 0, {}
    while pos < len(data):
        (n,) = struct.unpack("<Q", data[pos : pos + 8])
        body = data[pos + 12 : pos + 12 + n]
        pos += 16 + n
        step = 0
        for number, value in _fields(body):
            if number == 2:
                step = value
            elif number == 5:
                for _, v in _fields(value):
                    tag, simple = "", None
                    for vn, vv in _fields(v):
                        if vn == 1:
                            tag = vv.decode()
                        elif vn == 2:
                            (simple,) = struct.unpack("<f", vv)
                    if simple is not None:
                        out.setdefault(tag, []).append((step, simple))
    return out


def main(argv: List[str]) -> int:
    if len(argv) != 1:
        print("usage: python -m interplay.tensorboard RUNS_DIR_OR_RUN_DIR", file=sys.stderr)
        return 2
    paths = write_all(argv[0])
    for p in paths:
        print(p)
    if not paths:
        print(f"no metrics.jsonl under {argv[0]}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
