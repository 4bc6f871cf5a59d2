"""Regenerate the committed assets from the robot descriptions.

    python -m biped_envs.assets            # the URDF files (instant)
    python -m biped_envs.assets --gaits    # also solve and write the default reference gaits (~1 min)
"""
import argparse

from biped_envs.robot_files import write_assets

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--gaits", action="store_true", help="also solve the default optimal gaits")
    args = parser.parse_args()
    for path in write_assets():
        print(f"wrote {path}")
    if args.gaits:
        from biped_envs.gaits import write_gaits

        for path in write_gaits():
            print(f"wrote {path}")
