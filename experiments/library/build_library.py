"""Build the study's motion library: every clip in the repository and in ../shared/motions/ (when
present), plus three clips of the data tool's synthetic generator (tagged ``synthetic``), as a
folder with ``manifest.yaml`` (docs/motion_library.md). Real clips are listed by absolute path;
synthetic ones are written into the folder as BeyondMimic .npz.

    python experiments/library/build_library.py OUT_DIR
"""

from __future__ import annotations

import argparse
from pathlib import Path

from kfa.data.classify import classify_heights
from kfa.data.synthetic import jump_clip, squat_clip, sway_clip
from kfa.motion.default_motion import SHIPPED
from kfa.motion.ground import ground_heights
from kfa.motion.io import load_motion, save_motion
from kfa.motion.library import MANIFEST_NAME, ClipEntry, write_manifest
from kfa.robot import default_robot

REPO = Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared" / "motions"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path)
    a = ap.parse_args()
    robot = default_robot()
    a.out.mkdir(parents=True, exist_ok=True)
    entries = []
    real = [("default", SHIPPED)] + [(p.stem, p) for p in sorted(SHARED.glob("*.npz"))]
    for name, path in real:
        m = load_motion(path, robot)
        label = classify_heights(ground_heights(robot, m), m.fps).label
        entries.append(ClipEntry(Path(path).resolve(), name, 1.0, [label, "real"]))
    for name, make in (("synthetic_squat", squat_clip), ("synthetic_jump", jump_clip), ("synthetic_sway", sway_clip)):
        clip = make(robot)
        path = a.out / f"{name}.npz"
        save_motion(clip.motion, path, "beyondmimic", robot)
        entries.append(ClipEntry(path, name, 1.0, ["Jump" if clip.airborne.any() else "Ground", "synthetic"]))
    write_manifest(a.out / MANIFEST_NAME, entries)
    for e in entries:
        print(f"{e.name}: {e.path} {e.tags}")
    print(f"{a.out / MANIFEST_NAME}: {len(entries)} clips")


if __name__ == "__main__":
    main()
