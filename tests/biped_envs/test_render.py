import numpy as np

from biped_envs.render_robots import main, render_standing


def test_render_writes_a_png_that_shows_the_robot(tmp_path):
    main(["--out", str(tmp_path), "--robot", "dany_walker", "--size", "96"])
    import matplotlib.pyplot as plt

    image = plt.imread(tmp_path / "dany_walker.png")
    assert image.shape[:2] == (96, 96)
    # the picture follows the robot's configuration: standing and crouched renders differ
    standing = render_standing("dany_walker", 96, 96)
    crouched = render_standing("dany_walker", 96, 96, q=np.array([0, 0.6, -1.2, 0.6, 0, 0, -0.6, 1.2, -0.6, 0]))
    assert np.abs(standing.astype(int) - crouched.astype(int)).sum() > 1000
