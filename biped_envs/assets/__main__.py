"""Generate the assets from the robot descriptions: the URDF and MJCF files and, with ``--gaits``, the default
reference gaits.

    python -m biped_envs.assets                             # the URDF and MJCF files, to runs/assets (instant)
    python -m biped_envs.assets --out biped_envs/assets     # rewrite the shipped URDF and MJCF files
    python -m biped_envs.assets --gaits      # and solve the default optimal gaits afresh (~15 s), to runs/assets/gaits

Today's solver reaches other optima than the shipped gaits' for planar7 and Dany Walker (the README's optimal-gait
results): write them over the shipped files only on purpose.

The gaits go to ``<out>/gaits``. The env loads the shipped files (``biped_envs/assets``); the tests check
that the shipped URDF and MJCF files equal what the descriptions generate.
"""
import argparse
from pathlib import Path

from biped_envs.robot_files import write_assets

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--gaits", action="store_true", help="also solve the default optimal gaits")
    parser.add_argument("--out", type=Path, default=Path("runs/assets"),
                        help="output directory (default runs/assets; the shipped files: biped_envs/assets)")
    args = parser.parse_args()
    for path in write_assets(args.out):
        print(f"wrote {path}")
    if args.gaits:
        from biped_envs.gaits import write_gaits

        for path in write_gaits(args.out / "gaits"):
            print(f"wrote {path}")
