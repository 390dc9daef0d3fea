"""Tests of graphics.render: viewport, near clipping, rasterizer, z-buffer, culling, shading."""

from __future__ import annotations

import numpy as np
import pytest

from graphics import meshes
from graphics.camera import look_at, orthographic, perspective, pixel_to_ndc
from graphics.illumination import Light, Material, shade
from graphics.picking import pick, pick_ray
from graphics.render import clip_near, face_buffer, render, viewport
from graphics.shading import vertex_normals
from tests.graphics.helpers import inside_strictly, pixel_centres

EYE4 = np.eye(4)
FRONT_VIEW = look_at([0.0, 0.0, 3.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0])
PROJECTION = perspective(np.radians(45.0), 1.0, 0.5, 10.0)
AMBIENT_ONLY = Light([0.0, 0.0, 10.0], ambient=1.0, diffuse=0.0, specular=0.0)


def camera_kwargs(width=64, height=64, view=FRONT_VIEW, projection=PROJECTION, model=EYE4):
    return dict(model=model, view=view, projection=projection, width=width, height=height)


# --- viewport ------------------------------------------------------------------


def test_viewport_inverts_camera_pixel_to_ndc():
    rng = np.random.default_rng(0)
    px, py = rng.uniform(0, 640, 50), rng.uniform(0, 480, 50)
    x, y = pixel_to_ndc(px, py, 640, 480)
    window = viewport(np.stack([x, y, np.zeros(50)], axis=1), 640, 480)
    np.testing.assert_allclose(window[:, :2], np.stack([px, py], axis=1), atol=1e-9)
    np.testing.assert_allclose(window[:, 2], 0.5)


# --- clip_near -----------------------------------------------------------------


def test_clip_near_keeps_whole_triangles_and_drops_those_behind():
    clip = [[0, 0, 0, 1], [1, 0, 0, 1], [0, 1, 0, 1], [0, 0, -5, 1], [1, 0, -5, 1], [0, 1, -5, 1]]
    faces, parent, sources, t = clip_near(clip, [[0, 1, 2], [3, 4, 5]])
    np.testing.assert_array_equal(faces, [[0, 1, 2]])
    np.testing.assert_array_equal(parent, [0])
    assert len(sources) == 6 and np.all(t == 0)


def test_clip_near_cut_points_lie_on_the_near_plane_and_keep_the_winding():
    rng = np.random.default_rng(0)
    clip = np.column_stack([rng.normal(size=(30, 3)), rng.uniform(0.5, 2, 30)])
    faces = rng.permuted(np.tile(np.arange(30), (20, 1)), axis=1)[:, :3]
    out, parent, sources, t = clip_near(clip, faces)
    a, b = clip[sources[:, 0]], clip[sources[:, 1]]
    points = a + t[:, None] * (b - a)
    new = np.arange(len(clip), len(points))
    np.testing.assert_allclose(points[new, 2] + points[new, 3], 0.0, atol=1e-12)
    assert np.all(points[out][..., 2] + points[out][..., 3] >= -1e-12)

    # same orientation as the parent in the (x, y) plane of clip space
    def ccw(p):
        u, v = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
        return u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]

    pieces = ccw(points[out])
    keep = np.abs(pieces) > 1e-9
    assert np.all(np.sign(pieces[keep]) == np.sign(ccw(clip[faces][parent])[keep]))


def test_clip_near_cuts_a_shared_edge_at_the_same_point_in_both_triangles():
    rng = np.random.default_rng(0)
    clip = np.column_stack([rng.normal(size=(4, 2)), [0.3, -2.7, 0.9, 0.4], rng.uniform(1, 2, 4)])
    # edge 1-2 crosses the near plane (vertex 1 is behind it) and is in both faces
    faces, parent, sources, t = clip_near(clip, [[0, 1, 2], [2, 1, 3]])
    points = clip[sources[:, 0]] + t[:, None] * (clip[sources[:, 1]] - clip[sources[:, 0]])
    on_shared = np.flatnonzero(np.all(np.sort(sources, axis=1) == [1, 2], axis=1))
    assert len(on_shared) == 2 and set(parent) == {0, 1}
    np.testing.assert_array_equal(points[on_shared[0]], points[on_shared[1]])


# --- face_buffer: coverage, depth test, clipping, culling ----------------------


def test_a_single_triangle_covers_the_pixels_whose_ndc_centre_is_inside():
    width, height = 48, 32
    triangle = np.array([[-0.8, -0.7, 0.0], [0.9, -0.2, 0.0], [-0.1, 0.85, 0.0]])
    face, _ = face_buffer(triangle, [[0, 1, 2]], **camera_kwargs(width, height, EYE4, EYE4))
    x, y = pixel_to_ndc(*pixel_centres(width, height).T, width, height)
    inside, undecided = inside_strictly(np.stack([x, y], axis=1), *triangle[:, :2], 1e-9)
    got = face.ravel() == 0
    np.testing.assert_array_equal(got[~undecided], inside[~undecided])
    assert inside.sum() > 300


def test_what_is_drawn_at_a_pixel_is_what_picking_that_pixel_hits():
    vertices, faces = meshes.uv_sphere(12, 24)
    # off-axis, so that no pixel centre lies exactly on a projected edge
    view = look_at([0.31, 0.17, 3.0], [0.02, -0.03, 0.0], [0.1, 1.0, 0.0])
    kwargs = camera_kwargs(40, 30, view, perspective(np.radians(45.0), 40 / 30, 0.5, 10))
    face, _ = face_buffer(vertices, faces, **kwargs)
    rng = np.random.default_rng(0)
    ys, xs = np.nonzero(face >= 0)
    agree = 0
    chosen = rng.choice(len(xs), 60, replace=False)
    for i in chosen:
        origin, direction = pick_ray(xs[i], ys[i], 40, 30, kwargs["view"], kwargs["projection"])
        index, _ = pick(origin, direction, vertices[faces])
        agree += index == face[ys[i], xs[i]]
    assert agree >= 59  # a pixel centre within rounding of an edge may go either way


def test_nearer_triangle_wins_whatever_the_drawing_order():
    near = [[-1, -1, 0.5], [1, -1, 0.5], [0, 1, 0.5]]
    far = [[-1, 1, -0.5], [0, -1, -0.5], [1, 1, -0.5]]
    vertices = np.array(near + far, dtype=float)
    kwargs = camera_kwargs(32, 32, EYE4, orthographic(-1, 1, -1, 1, -1, 1))
    near_alone, _ = face_buffer(vertices, [[0, 1, 2]], **kwargs)
    far_alone, _ = face_buffer(vertices, [[3, 4, 5]], **kwargs)
    overlap = (near_alone == 0) & (far_alone == 0)
    assert overlap.sum() > 50
    first, depth_first = face_buffer(vertices, [[0, 1, 2], [3, 4, 5]], **kwargs)
    second, depth_second = face_buffer(vertices, [[3, 4, 5], [0, 1, 2]], **kwargs)
    assert np.all(first[overlap] == 0) and np.all(second[overlap] == 1)
    np.testing.assert_array_equal(depth_first, depth_second)
    # glOrtho with near = -1, far = 1: eye z = 0.5 maps to depth 0.25, z = -0.5 to 0.75
    np.testing.assert_allclose(depth_first[overlap], 0.25)


def test_equal_depth_goes_to_the_lower_face_index():
    square = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]
    twice = [[0, 1, 2], [0, 1, 2]]
    face, _ = face_buffer(square, twice, **camera_kwargs(16, 16, EYE4, EYE4))
    assert set(np.unique(face)) == {-1, 0}


def near_plane_scene():
    """A triangle reaching behind the near plane of a camera at the origin."""
    view = EYE4  # eye at the origin looking down -z
    projection = perspective(np.radians(90.0), 1.0, 1.0, 20.0)
    triangle = np.array([[-2.0, -1.0, -4.0], [2.0, -1.0, -4.0], [0.0, 1.0, 2.0]])
    return triangle, view, projection


def test_a_triangle_crossing_the_near_plane_draws_its_visible_part_like_a_hand_cut_one():
    triangle, view, projection = near_plane_scene()
    kwargs = camera_kwargs(64, 64, view, projection)
    clipped, _ = face_buffer(triangle, [[0, 1, 2]], **kwargs)
    # cut by hand in eye space at z = -1: along edges 1-2 and 2-0
    a, b, c = triangle
    s = (-1 - c[2]) / (b[2] - c[2])  # point on c -> b
    p_bc = c + s * (b - c)
    p_ca = c + s * (a - c)  # same fraction: a and b share z
    hand = np.array([a, b, p_bc, p_ca])
    reference, _ = face_buffer(hand, [[0, 1, 2], [0, 2, 3]], **kwargs)
    drawn, expected = clipped == 0, reference >= 0
    assert expected.sum() > 300
    assert np.sum(drawn != expected) <= 2  # rounding at the cut edges only


def test_near_plane_clipping_keeps_more_than_dropping_the_triangle_would():
    triangle, view, projection = near_plane_scene()
    kwargs = camera_kwargs(64, 64, view, projection)
    image = render(triangle, [[0, 1, 2]], lights=AMBIENT_ONLY, material=Material(), **kwargs)
    assert np.count_nonzero(image.any(axis=2)) > 300


def test_a_triangle_wholly_behind_the_camera_draws_nothing():
    _, view, projection = near_plane_scene()
    behind = np.array([[-2.0, -1.0, 4.0], [2.0, -1.0, 4.0], [0.0, 1.0, 2.0]])
    face, depth = face_buffer(behind, [[0, 1, 2]], **camera_kwargs(32, 32, view, projection))
    assert np.all(face == -1) and np.all(np.isinf(depth))


def test_a_sphere_seen_from_inside_is_culled_to_the_background():
    vertices, faces = meshes.uv_sphere(10, 20, radius=5.0)
    view = look_at([0.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0])
    image = render(
        vertices,
        faces,
        lights=Light([0, 0, 0]),
        material=Material(),
        background=(0.1, 0.2, 0.3),
        **camera_kwargs(32, 32, view, PROJECTION),
    )
    np.testing.assert_array_equal(image, np.broadcast_to([0.1, 0.2, 0.3], (32, 32, 3)))
    # and seen from outside it is not
    far_view = look_at([0, 0, 20], [0, 0, 0], [0, 1, 0])
    projection = perspective(np.radians(45.0), 1.0, 1.0, 50.0)
    outside = render(
        vertices,
        faces,
        lights=Light([0, 0, 30]),
        material=Material(),
        **camera_kwargs(32, 32, far_view, projection),
    )
    assert outside.any()


def test_a_reversed_triangle_vanishes():
    triangle = [[-0.5, -0.5, 0], [0.5, -0.5, 0], [0, 0.5, 0]]
    kwargs = camera_kwargs(16, 16, EYE4, EYE4)
    front, _ = face_buffer(triangle, [[0, 1, 2]], **kwargs)
    back, _ = face_buffer(triangle, [[0, 2, 1]], **kwargs)
    assert (front == 0).sum() > 20 and np.all(back == -1)


def test_a_mirroring_model_matrix_keeps_the_outside_in_front():
    # the sphere is symmetric under x -> -x, so mirrored it must look the same:
    # the near hemisphere, not the far one seen from inside
    vertices, faces = meshes.uv_sphere(8, 16)
    mirror = np.diag([-1.0, 1.0, 1.0, 1.0])
    plain, plain_depth = face_buffer(vertices, faces, **camera_kwargs(32, 32))
    mirrored, mirrored_depth = face_buffer(vertices, faces, **camera_kwargs(32, 32, model=mirror))
    covered = plain >= 0
    assert covered.sum() > 300
    np.testing.assert_array_equal(mirrored >= 0, covered)
    np.testing.assert_allclose(mirrored_depth[covered], plain_depth[covered], atol=1e-9)


def test_fragments_beyond_the_far_plane_are_discarded():
    square = [[-1, -1, -30], [1, -1, -30], [1, 1, -30], [-1, 1, -30]]
    view = EYE4
    face, _ = face_buffer(square, [[0, 1, 2], [0, 2, 3]], **camera_kwargs(16, 16, view))
    assert np.all(face == -1)  # far is 10
    near_enough = np.array(square, float) * [1, 1, 0.2]  # z = -6
    face, _ = face_buffer(near_enough, [[0, 1, 2], [0, 2, 3]], **camera_kwargs(16, 16, view))
    assert (face >= 0).any()


# --- shading -------------------------------------------------------------------


def lit_sphere(shading, n_lat=24, n_lon=48, light=(3.0, 3.0, 5.0), material=None, size=64):
    vertices, faces = meshes.uv_sphere(n_lat, n_lon)
    return render(
        vertices,
        faces,
        lights=Light(list(light)),
        shading=shading,
        material=material or Material(kd=[0.8, 0.3, 0.2]),
        **camera_kwargs(size, size),
    )


def test_flat_shading_gives_one_colour_per_face():
    vertices, faces = meshes.uv_sphere(8, 12)
    kwargs = camera_kwargs(64, 64)
    image = render(
        vertices, faces, lights=Light([3, 3, 5]), material=Material(), shading="flat", **kwargs
    )
    face, _ = face_buffer(vertices, faces, **kwargs)
    seen = np.unique(face[face >= 0])
    assert len(seen) > 20
    for index in seen:
        colours = image[face == index]
        np.testing.assert_array_equal(colours, np.broadcast_to(colours[0], colours.shape))


@pytest.mark.parametrize("shading", ["gouraud", "phong"])
def test_smooth_shading_varies_inside_a_face(shading):
    vertices, faces = meshes.uv_sphere(8, 12)
    kwargs = camera_kwargs(64, 64)
    image = render(
        vertices, faces, lights=Light([3, 3, 5]), material=Material(), shading=shading, **kwargs
    )
    face, _ = face_buffer(vertices, faces, **kwargs)
    biggest = np.bincount(face[face >= 0]).argmax()
    assert np.ptp(image[face == biggest], axis=0).max() > 0.01


def test_phong_catches_a_highlight_that_gouraud_misses_on_a_coarse_sphere():
    material = Material(kd=0.3, ks=1.0, shininess=200.0)
    # a light whose mirror direction to the eye lies between the vertices
    gouraud = lit_sphere("gouraud", 5, 7, light=(1.0, 1.5, 6.0), material=material)
    phong = lit_sphere("phong", 5, 7, light=(1.0, 1.5, 6.0), material=material)
    assert phong.sum(axis=2).max() > gouraud.sum(axis=2).max() + 0.3


def test_the_brightest_point_of_a_diffuse_sphere_faces_the_light():
    light = np.array([2.0, 1.5, 6.0])
    image = lit_sphere("phong", 48, 96, light=tuple(light), material=Material(ks=0.0), size=96)
    brightness = image.sum(axis=2)
    ys, xs = np.nonzero(brightness >= brightness.max() - 1e-3)
    # the point of the unit sphere towards the light has n . l = 1
    target = light / np.linalg.norm(light)
    clip = PROJECTION @ FRONT_VIEW @ np.append(target, 1.0)
    expected = viewport((clip[:3] / clip[3])[None], 96, 96)[0, :2]
    assert np.hypot(xs.mean() - expected[0], ys.mean() - expected[1]) < 2.0


def test_gouraud_is_close_to_phong_for_diffuse_light_on_a_plane():
    vertices, faces = meshes.plane(2.0, 3)
    kwargs = camera_kwargs(48, 48)
    light, material = Light([0.5, 0.3, 2.0]), Material(ks=0.0)
    gouraud = render(vertices, faces, lights=light, material=material, shading="gouraud", **kwargs)
    phong = render(vertices, faces, lights=light, material=material, shading="phong", **kwargs)
    covered = phong.any(axis=2)
    # diffuse light varies smoothly over a plane: interpolating it is close
    assert np.abs(gouraud - phong)[covered].max() < 0.05
    assert np.abs(gouraud - phong)[covered].max() > 0  # but not the same computation


# --- textures ------------------------------------------------------------------


def textured_square(texture, shading="phong", material=None, light=None, view=FRONT_VIEW):
    vertices, faces = meshes.plane(2.0, 2)
    uv = vertices[:, :2] / 2.0 + 0.5
    return render(
        vertices,
        faces,
        lights=light or Light([0.3, 0.2, 3.0]),
        material=material or Material(ks=0.0),
        shading=shading,
        texture=texture,
        uv=uv,
        **camera_kwargs(48, 48, view=view),
    )


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_a_constant_texture_multiplies_the_untextured_colour(shading):
    colour = np.array([0.5, 1.0, 0.25])
    plain = textured_square(np.ones((4, 4, 3)), shading)
    tinted = textured_square(np.broadcast_to(colour, (4, 4, 3)), shading)
    np.testing.assert_allclose(tinted, plain * colour, atol=1e-12)
    assert plain.max() > 0.3


def test_the_specular_highlight_is_added_on_top_of_the_texture():
    black = np.zeros((2, 2, 3))
    shiny = Material(ka=0.0, kd=0.0, ks=1.0, shininess=4.0)
    image = textured_square(black, material=shiny, light=Light([0.0, 0.0, 3.0]))
    assert image.max() > 0.5
    np.testing.assert_allclose(image[..., 0], image[..., 2])  # white, not tinted


def test_texture_lookup_is_perspective_correct():
    # a ramp texture whose red channel equals u at texel centres, so red = u
    n = 64
    ramp = np.zeros((1, n, 3))
    ramp[0, :, 0] = (np.arange(n) + 0.5) / n
    view = look_at([2.5, 0.0, 1.2], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0])  # grazing
    material = Material(ka=1.0, kd=0.0, ks=0.0)
    image = textured_square(ramp, material=material, light=AMBIENT_ONLY, view=view)
    ys, xs = np.nonzero(image[..., 0] > 0)
    checked = 0
    for x, y in zip(xs, ys, strict=True):
        origin, direction = pick_ray(x, y, 48, 48, view, PROJECTION)
        hit = origin + (-origin[2] / direction[2]) * direction  # the plane z = 0
        u = hit[0] / 2.0 + 0.5
        if 0.1 < u < 0.9 and abs(hit[1]) < 0.95:
            assert image[y, x, 0] == pytest.approx(u, abs=1e-6)
            checked += 1
    assert checked > 100


# --- errors --------------------------------------------------------------------


def good_arguments():
    vertices, faces = meshes.uv_sphere(4, 6)
    return dict(
        vertices=vertices,
        faces=faces,
        lights=Light([0, 0, 5]),
        material=Material(),
        **camera_kwargs(8, 8),
    )


@pytest.mark.parametrize(
    ("change", "match"),
    [
        (dict(vertices=np.zeros((4, 2))), "vertices must have shape \\(N, 3\\); got \\(4, 2\\)"),
        (dict(faces=[[0, 1]]), "faces must have shape \\(F, 3\\); got \\(1, 2\\)"),
        (dict(faces=[[0, 1, 99]]), "faces must index vertices in \\[0, 19\\]; got \\[0, 1, 99\\]"),
        (dict(faces=[[0, 1, -1]]), "faces must index vertices"),
        (dict(faces=[[0, 1, 2.5]]), "faces must hold integer vertex indices"),
        (dict(shading="toon"), "shading must be one of 'flat', 'gouraud', 'phong'; got 'toon'"),
        (dict(texture=np.ones((2, 2, 3))), "uv must be given with texture"),
        (dict(texture=np.ones((2, 2)), uv=np.zeros((20, 2))), "texture must have shape"),
        (dict(texture=np.ones((2, 2, 3)), uv=np.zeros((5, 2))), "uv must have shape \\(20, 2\\)"),
        (dict(width=0), "width must be an integer in \\[1, inf\\); got 0"),
        (dict(height=-3), "height must be an integer in \\[1, inf\\); got -3"),
        (dict(width=2.5), "width must be an integer; got 2.5"),
        (dict(model=np.eye(3)), "model must have shape \\(4, 4\\); got \\(3, 3\\)"),
        (dict(view=np.zeros((4, 4))), "view must be invertible"),
        (dict(projection=np.full((4, 4), np.nan)), "projection must be finite"),
        (dict(model=np.ones((4, 4))), "model must be affine"),
        (dict(background=(0, 0, 2)), "background must lie in \\[0, 1\\]"),
    ],
)
def test_render_bad_arguments_raise_naming_the_argument(change, match):
    arguments = good_arguments() | change
    with pytest.raises(ValueError, match=match):
        render(arguments.pop("vertices"), arguments.pop("faces"), **arguments)


def test_render_returns_a_float_image_of_the_asked_size_even_when_empty():
    arguments = good_arguments() | dict(width=7, height=5)
    arguments["faces"] = np.zeros((0, 3), dtype=np.int64)
    image = render(arguments.pop("vertices"), arguments.pop("faces"), **arguments)
    assert image.shape == (5, 7, 3) and image.dtype == np.float64 and not image.any()


def test_clip_near_bad_arguments_raise_naming_the_argument():
    with pytest.raises(ValueError, match="clip must have shape \\(N, 4\\)"):
        clip_near(np.zeros((3, 3)), [[0, 1, 2]])
    with pytest.raises(ValueError, match="faces must index vertices in \\[0, 2\\]"):
        clip_near(np.zeros((3, 4)), [[0, 1, 3]])


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_a_zero_area_face_is_left_out_in_every_shading(shading):
    # The course's one rule: a triangle of zero area covers nothing and is
    # skipped where triangles are drawn (render, zbuffer, scanline_render).
    vertices = [[-1, -1, 0], [1, -1, 0], [0, 1, 0], [2, 2, 0], [3, 3, 0]]
    kwargs = dict(lights=Light([0, 0, 5]), material=Material(), shading=shading)
    kwargs |= camera_kwargs(8, 8)
    with_flat = render(vertices, [[0, 1, 2], [0, 0, 3], [2, 3, 4]], **kwargs)
    without = render(vertices, [[0, 1, 2]], **kwargs)
    np.testing.assert_allclose(with_flat, without, atol=1e-12)
    assert with_flat.any()


def test_face_buffer_names_faces_by_their_index_among_all_when_some_have_zero_area():
    vertices = [[-1, -1, 0], [1, -1, 0], [0, 1, 0], [2, 2, 0]]
    face, _ = face_buffer(vertices, [[0, 0, 3], [0, 1, 2]], **camera_kwargs(8, 8))
    assert set(np.unique(face).tolist()) == {-1, 1}


def test_per_corner_uv_removes_the_seam_smear_of_a_textured_sphere():
    from graphics.textures import spherical_uv

    vertices, faces = meshes.uv_sphere(16, 32)
    uv = spherical_uv(vertices)
    n = 256
    ramp = np.zeros((4, n, 3))
    ramp[..., 0] = (np.arange(n) + 0.5) / n  # red = u
    view = look_at([3.0, 0.0, 0.4], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0])  # facing the seam at +x
    kwargs = dict(lights=AMBIENT_ONLY, material=Material(ka=1.0, kd=0.0, ks=0.0), texture=ramp)
    kwargs |= camera_kwargs(96, 96, view)
    seamed = render(vertices, faces, uv=uv, **kwargs)
    seamless = render(vertices, faces, uv=meshes.seamless_uv(uv, faces), **kwargs)

    # near the seam, away from the poles (where every u meets), u is close to
    # 0 or 1; mid-range red there is the smear
    def smeared(image):
        red = image[36:60, 40:56, 0]
        return np.count_nonzero((red > 0.3) & (red < 0.7))

    assert smeared(seamed) > 100
    # at most the one pixel column on u = 0 itself, where bilinear filtering
    # rightly blends the last texel with the first
    assert smeared(seamless) <= 24


def test_per_corner_uv_equal_to_per_vertex_uv_gives_the_same_image():
    vertices, faces = meshes.plane(2.0, 3)
    uv = vertices[:, :2] / 2.0 + 0.5
    texture = np.random.default_rng(0).uniform(size=(5, 7, 3))
    kwargs = dict(lights=Light([0.3, 0.2, 3.0]), material=Material(), texture=texture)
    kwargs |= camera_kwargs(32, 32)
    a = render(vertices, faces, uv=uv, **kwargs)
    b = render(vertices, faces, uv=uv[faces], **kwargs)
    np.testing.assert_allclose(a, b, atol=1e-12)
    assert np.ptp(a) > 0.2


@pytest.mark.parametrize(
    "change, match",
    [
        (dict(lights="nonsense"), "lights must be a Light or a sequence of Lights; got str"),
        (
            dict(lights=[Light([0, 0, 5]), (0, 0, 1)]),
            "lights must be Light objects; got tuple at 1",
        ),
        (dict(material="x"), "material must be a Material; got str"),
    ],
)
def test_render_checks_lights_and_material_even_when_nothing_is_visible(change, match):
    # The camera looks away from the mesh: no fragment is ever lit.
    arguments = good_arguments() | camera_kwargs(8, 8, look_at([0, 0, -5], [0, 0, -10], [0, 1, 0]))
    nothing = render(arguments.pop("vertices"), arguments.pop("faces"), **arguments)
    assert not nothing.any()
    arguments = good_arguments() | camera_kwargs(8, 8, look_at([0, 0, -5], [0, 0, -10], [0, 1, 0]))
    with pytest.raises(ValueError, match=match):
        render(arguments.pop("vertices"), arguments.pop("faces"), **arguments | change)


@pytest.mark.parametrize("shading", ["gouraud", "phong"])
def test_vertices_in_no_face_are_allowed_and_change_nothing(shading):
    vertices, faces = meshes.uv_sphere(6, 10)
    extra = np.concatenate([[[5.0, 5.0, 5.0]], vertices])  # an unused vertex 0
    kwargs = dict(lights=Light([3, 3, 5]), material=Material(), shading=shading)
    kwargs |= camera_kwargs(24, 24)
    np.testing.assert_array_equal(
        render(extra, faces + 1, **kwargs), render(vertices, faces, **kwargs)
    )


# --- phong over many pixels ------------------------------------------------------


def ray_hits(vertices, faces, face, view, projection):
    """Independent of the rasterizer: where each covered pixel's ray meets its face.

    Returns the pixels (ys, xs), the world-space hit points and their 3-D
    barycentric weights in the face, found by intersecting the pick ray with
    the face's plane (Cramer's rule on the edge vectors).
    """
    height, width = face.shape
    ys, xs = np.nonzero(face >= 0)
    origin, direction = pick_ray(xs, ys, width, height, view, projection)
    a, b, c = (vertices[faces[face[ys, xs], k]] for k in range(3))
    normal = np.cross(b - a, c - a)
    t = np.sum((a - origin) * normal, axis=1) / np.sum(direction * normal, axis=1)
    hit = origin + t[:, None] * direction
    area = np.sum(normal * normal, axis=1)
    beta = np.sum(np.cross(hit - a, c - a) * normal, axis=1) / area
    gamma = np.sum(np.cross(b - a, hit - a) * normal, axis=1) / area
    return ys, xs, hit, np.stack([1 - beta - gamma, beta, gamma], axis=1)


def test_phong_normals_need_only_the_faces_around_the_vertices_drawn():
    # Triangle 0 faces the camera. Faces 1 and 2 are edge-on (the plane x = 0
    # holds the eye) and back to back, and share vertex 0 with it; face 3
    # touches no vertex drawn. Summed over faces 1 and 2 alone, vertex 3's
    # normals cancel: render must not take that for the mesh's normal there.
    vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -0.5, -1], [0, 0.5, -1], [0, 0, -2]]
    faces = [[0, 1, 2], [3, 0, 4], [3, 4, 0], [3, 4, 5]]
    kwargs = dict(camera_kwargs(32, 32), lights=Light([1.0, 2.0, 4.0]), material=Material())
    assert np.all(np.isfinite(vertex_normals(vertices, faces)))  # the whole mesh has normals
    with pytest.raises(ValueError, match="the face normals at vertex 3 cancel"):
        vertex_normals(vertices[:5], faces[:3])  # the faces around the vertices drawn
    image = render(vertices, faces, **kwargs)
    alone = render(vertices, faces[:1], **kwargs)
    assert np.count_nonzero(image.any(axis=2)) > 20
    np.testing.assert_allclose(image, alone, atol=1e-12)


def test_phong_pixels_are_shade_at_the_ray_hit_with_interpolated_normals():
    # 128 x 128 covers about 9,000 pixels: more than one chunk of fragments.
    vertices, faces = meshes.uv_sphere(10, 20)
    kwargs = camera_kwargs(128, 128)
    lights = [Light([3.0, 3.0, 5.0]), Light([-4.0, 1.0, 2.0], diffuse=[0.2, 0.6, 0.9])]
    material = Material(kd=[0.8, 0.3, 0.2], ks=0.6, shininess=24.0)
    image = render(vertices, faces, lights=lights, material=material, shading="phong", **kwargs)
    face, _ = face_buffer(vertices, faces, **kwargs)
    ys, xs, hit, bary = ray_hits(vertices, faces, face, kwargs["view"], kwargs["projection"])
    assert len(ys) > 8192
    normals = vertex_normals(vertices, faces)[faces[face[ys, xs]]]  # (K, 3, 3)
    expected = shade(hit, np.einsum("kj,kjc->kc", bary, normals), [0.0, 0.0, 3.0], lights, material)
    np.testing.assert_allclose(image[ys, xs], expected, atol=1e-9)
    assert np.all(image[face < 0] == 0.0)


def test_phong_pixels_are_shade_at_the_ray_hit_where_two_meshes_overlap():
    # Where the spheres overlap the depth test reorders the fragments, so the
    # shading's chunks hold fragments of many triangles in no order.
    sphere, sphere_faces = meshes.uv_sphere(10, 20)
    vertices = np.concatenate([sphere, sphere * 0.6 + [0.5, 0.2, 0.9]])
    faces = np.concatenate([sphere_faces, sphere_faces + len(sphere)])
    kwargs = camera_kwargs(128, 128)
    lights = [Light([3.0, 3.0, 5.0])]
    material = Material(kd=[0.8, 0.3, 0.2], ks=0.6, shininess=24.0)
    image = render(vertices, faces, lights=lights, material=material, shading="phong", **kwargs)
    face, _ = face_buffer(vertices, faces, **kwargs)
    alone = [
        face_buffer(vertices, faces[part], **kwargs)[0] >= 0
        for part in np.split(np.arange(len(faces)), 2)
    ]
    assert np.count_nonzero(alone[0] & alone[1]) > 1000
    seen = np.unique(face[face >= 0])
    assert seen.min() < len(sphere_faces) <= seen.max()  # both spheres show
    ys, xs, hit, bary = ray_hits(vertices, faces, face, kwargs["view"], kwargs["projection"])
    normals = vertex_normals(vertices, faces)[faces[face[ys, xs]]]  # (K, 3, 3)
    expected = shade(hit, np.einsum("kj,kjc->kc", bary, normals), [0.0, 0.0, 3.0], lights, material)
    np.testing.assert_allclose(image[ys, xs], expected, atol=1e-9)
    assert np.all(image[face < 0] == 0.0)


def test_a_white_texture_leaves_a_phong_image_unchanged_over_many_pixels():
    # The texture splits the lighting in two parts; both go through the chunks.
    vertices, faces = meshes.uv_sphere(10, 20)
    kwargs = dict(lights=Light([3.0, 3.0, 5.0]), material=Material(ka=0.1, kd=0.4, ks=0.4))
    kwargs |= camera_kwargs(128, 128)
    plain = render(vertices, faces, **kwargs)
    uv = np.random.default_rng(0).uniform(size=(len(vertices), 2))
    white = render(vertices, faces, texture=np.ones((3, 5, 3)), uv=uv, **kwargs)
    assert np.count_nonzero(plain.any(axis=2)) > 8192
    assert plain.max() < 1.0  # nothing clipped, so the split changes only rounding
    np.testing.assert_allclose(white, plain, atol=1e-12)


def test_a_render_of_one_fragment_shades_it_as_a_render_of_many_does():
    # One visible fragment takes render's path for fragments in any order (it makes no runs);
    # beside a second triangle the same fragment takes the path of fragments in runs.
    width = height = 8
    centre = np.array([2 * 3 / width - 1, 1 - 2 * 3 / height])  # pixel (3, 3) in NDC
    small = np.array([[-0.05, -0.04, 0.0], [0.05, -0.03, 0.1], [0.0, 0.05, -0.1]])
    small[:, :2] += centre
    big = np.array([[0.3, -0.9, 0.0], [0.9, -0.9, 0.0], [0.6, -0.3, 0.2]])
    light = Light([0.5, 1.0, 2.0])
    kwargs = dict(**camera_kwargs(width, height, EYE4, EYE4), lights=light, material=Material())
    face, _ = face_buffer(small, [[0, 1, 2]], **camera_kwargs(width, height, EYE4, EYE4))
    assert (face >= 0).sum() == 1 and face[3, 3] == 0
    alone = render(small, [[0, 1, 2]], **kwargs)
    both = render(np.vstack([small, big]), [[0, 1, 2], [3, 4, 5]], **kwargs)
    assert alone[3, 3].max() > 0  # lit, not background
    np.testing.assert_array_equal(alone[3, 3], both[3, 3])
    assert (alone.reshape(-1, 3).any(axis=1)).sum() == 1
