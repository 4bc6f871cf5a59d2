"""Regenerate the committed URDF files from the robot descriptions: ``python -m biped_envs.assets``."""
from biped_envs.robot_files import write_assets

if __name__ == "__main__":
    for path in write_assets():
        print(f"wrote {path}")
