"""The figure toolkit: no figure is written with a text beyond its edges."""
import pytest

from reference.plotting import clipped_texts, pyplot, save_figure


def test_a_title_too_long_for_its_figure_is_set_smaller_until_it_fits(tmp_path):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5, 2), dpi=90)
    ax.plot([0, 1], [0, 1])
    title = ax.set_title("after compensation (pattern 3): H = 0.86 m, rho = 0.7213, T_d = 0.175 s, T_s = 0.70 s")
    fig.tight_layout()
    fig.canvas.draw()
    assert title in clipped_texts(fig)  # as drawn, the title runs off the figure
    size = title.get_fontsize()
    save_figure(fig, tmp_path / "t.png")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig).draw()  # the closed figure, laid out as it was written
    assert title.get_fontsize() < size and clipped_texts(fig) == []
    assert (tmp_path / "t.png").stat().st_size > 0


def test_a_text_that_cannot_fit_is_refused(tmp_path):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(2, 2))
    ax.set_title("x" * 2000)
    with pytest.raises(ValueError, match="do not fit"):
        save_figure(fig, tmp_path / "t.png", shrink_steps=3)
    assert not (tmp_path / "t.png").exists()
