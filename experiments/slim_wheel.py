"""Rewrite a wheel without some of its folders, so that the wheels a GPU call carries fit beside
the tree in the device's per-call limit.

    python3 experiments/slim_wheel.py WHEEL PREFIX...

Every member whose path starts with a PREFIX (a folder inside the wheel, ending in '/') is
dropped, and so is its line in the wheel's RECORD; the other members are copied unchanged.
mujoco-mjx 3.17.0 ships 6.5 of its 7.3 MB as `mujoco/mjx/test_data/` (the models of its own
tests), which nothing here imports: `experiments/device_wheels.sh` drops it, and mujoco-core's
`doc/`, `include/` and `testdata/` (~1 MB compressed). A PREFIX that
matches nothing, or one that is not a folder, is refused by name, so a new wheel layout cannot
be "slimmed" by nothing unnoticed.
"""

import sys
import zipfile
from pathlib import Path


def slim(wheel: Path, prefixes: list[str]) -> dict[str, int]:
    """Rewrite `wheel` in place without the members under `prefixes`;
    {prefix: bytes dropped (uncompressed)}."""
    wheel = Path(wheel)
    for prefix in prefixes:
        if not prefix.endswith("/") or prefix.startswith("/"):
            raise ValueError(f"prefix {prefix!r} must be a folder inside the wheel, "
                             "relative, ending in '/'")
    with zipfile.ZipFile(wheel) as source:
        members = source.infolist()
        under = {p: [m for m in members if m.filename.startswith(p)] for p in prefixes}
        empty = [p for p, matched in under.items() if not matched]
        if empty:
            raise ValueError(f"{wheel.name} has nothing under {', '.join(empty)}; its members "
                             f"start with: {sorted({m.filename.split('/')[0] for m in members})}")
        records = [m for m in members if m.filename.endswith(".dist-info/RECORD")]
        if len(records) != 1:
            raise ValueError(f"{wheel.name} has {len(records)} RECORD files, not 1")
        kept = [m for m in members if not m.filename.startswith(tuple(prefixes))]
        lines = source.read(records[0]).decode().splitlines(keepends=True)
        record = "".join(line for line in lines if not line.startswith(tuple(prefixes)))
        staged = wheel.with_suffix(".slim")
        with zipfile.ZipFile(staged, "w", zipfile.ZIP_DEFLATED) as target:
            for member in kept:
                data = record.encode() if member is records[0] else source.read(member)
                target.writestr(member, data)
    staged.replace(wheel)
    return {p: sum(m.file_size for m in matched) for p, matched in under.items()}


def main(argv: list[str]) -> int:
    if len(argv) < 2:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    wheel, prefixes = Path(argv[0]), argv[1:]
    if not wheel.is_file():
        print(f"no wheel at {wheel}", file=sys.stderr)
        return 2
    try:
        dropped = slim(wheel, prefixes)
    except ValueError as error:
        print(error, file=sys.stderr)
        return 2
    for prefix, size in dropped.items():
        print(f"[slim_wheel] {wheel.name}: dropped {prefix} ({size / 1e6:.1f} MB)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
