"""The regular-grid map helper of the figures (``vibrosync.plotting.common.grid_map``):
an image where the grid is even, drawn as ``pcolormesh(shading="nearest")`` draws the
same cells (Fig. 2 and Fig. 6 maps of 1000 x 1000 values)."""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from matplotlib import colors  # noqa: E402
from matplotlib.collections import QuadMesh  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.image import AxesImage  # noqa: E402

from vibrosync.plotting.common import grid_map  # noqa: E402


def _pixels(draw) -> np.ndarray:
    fig = Figure(figsize=(3, 2), dpi=100)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_axis_off()
    draw(ax)
    buf = io.BytesIO()
    fig.savefig(buf, format="rgba", dpi=100)
    return np.frombuffer(buf.getvalue(), dtype=np.uint8).reshape(200, 300, 4)


def test_even_grid_is_one_image_with_the_cells_of_a_nearest_mesh():
    x = np.linspace(2.0, 250.0, 15)
    y = np.linspace(0.0, 3.0, 10)
    z = np.arange(150.0).reshape(10, 15) % 7 - 3.0
    kw = {"cmap": "viridis", "norm": colors.Normalize(-3, 3)}
    fig = Figure()
    ax = fig.add_subplot()
    art = grid_map(ax, x, y, z, **kw)
    assert isinstance(art, AxesImage)
    dx, dy = (x[1] - x[0]), (y[1] - y[0])
    # cell edges half-way between points and half a step beyond the ends, as the mesh
    assert np.allclose(art.get_extent(), (x[0] - dx / 2, x[-1] + dx / 2,
                                          y[0] - dy / 2, y[-1] + dy / 2))
    assert np.allclose(ax.get_xlim(), (x[0] - dx / 2, x[-1] + dx / 2))
    assert art.get_rasterized()
    # the same picture as pcolormesh(shading="nearest"): the same colour (to the last
    # unit of 8-bit rounding: the mesh converts float colours, the image 8-bit ones) but
    # for pixels on a cell boundary, where the two rasterize the edge differently
    img = _pixels(lambda a: grid_map(a, x, y, z, **kw)).astype(int)
    mesh = _pixels(lambda a: a.pcolormesh(x, y, z, shading="nearest", **kw)).astype(int)
    same = np.all(np.abs(img - mesh) <= 1, axis=-1)
    assert same.mean() > 0.97


def test_uneven_axis_falls_back_to_the_mesh():
    x = np.array([0.0, 1.0, 3.0, 7.0])
    y = np.linspace(0.0, 1.0, 3)
    z = np.ones((3, 4))
    fig = Figure()
    ax = fig.add_subplot()
    art = grid_map(ax, x, y, z, cmap="gray")
    assert isinstance(art, QuadMesh)
    # nearest shading: the mesh's cell edges lie half-way between the points
    assert np.allclose(ax.get_xlim(), (-0.5, 9.0))
