"""metrics.figures: an empty comparison is refused, never an error of 0."""

import numpy as np
import pytest

from classic_shading.addon.lighting.metrics import EmptyComparison, figures


def test_an_empty_mask_is_refused():
    image = np.zeros((4, 4, 4))
    with pytest.raises(EmptyComparison, match="no pixel"):
        figures(image, image, np.zeros((4, 4), bool))


def test_figures_count_the_pixels_compared():
    image, ref = np.zeros((4, 4, 3)), np.zeros((4, 4, 3))
    image[0, 0] = (0.0, 0.3, 0.0)
    mask = np.zeros((4, 4), bool)
    mask[0, :3] = True
    f = figures(image, ref, mask)
    assert f.pixels == 3 and f.max_abs == pytest.approx(0.3)
    assert f.rmse == pytest.approx(np.sqrt(0.09 / 9))
    image[0, 1, 2] = np.nan
    assert figures(image, ref, mask).max_abs == np.inf
