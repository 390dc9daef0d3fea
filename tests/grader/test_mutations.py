"""Mutation tests: a learner's typical bug in a graded function costs that question points.

Each row of ``MUTATIONS`` replaces one reference function by a plausible
wrong version (a sign error, a transposed matrix, degrees for radians, a
missing normalisation, an off-by-one, swapped arguments, a wrong tie rule,
row- instead of column-vector convention, ...) and the suite must give that
question less than its full points.

To stay fast, the mutations of one suite are run in rounds: round k holds
the k-th mutation of every question at once (each suite's tests call only the
function of their own question, so mutations of different questions do not
interfere), and each round is one in-process ``run_suite``.
"""

from __future__ import annotations

import itertools
import types
from collections import defaultdict
from functools import cache
from typing import Any, NamedTuple

import numpy as np
import pytest

from grader.check import NamespaceSubmission
from grader.plugin import run_suite
from graphics import (
    camera,
    color,
    illumination,
    picking,
    pipeline,
    polygons,
    rasterization,
    render,
    shading,
    textures,
    transforms,
    visibility,
)
from tests.grader.test_questions import NOTEBOOKS, reference_namespace, reference_result


class Mutation(NamedTuple):
    notebook: str
    question: str
    bug: str
    function: Any


MUTATIONS: list[Mutation] = []


def add(notebook: str, question: str, bug: str, function: Any) -> None:
    """Register ``function`` as a buggy version of ``question`` in ``notebook``'s suite."""
    MUTATIONS.append(Mutation(notebook, question, bug, function))


def _arr(x: Any) -> np.ndarray:
    return np.asarray(x, dtype=np.float64)


# --- 01 transformations 2D ---

NB = "01_transformations_2d"
T = transforms


def _rotation_2d_sin_sign(theta):
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, s], [s, c]])


add(NB, "rotation_2d", "clockwise (transposed)", lambda theta: T.rotation_2d(theta).T)
add(NB, "rotation_2d", "degrees for radians", lambda theta: T.rotation_2d(np.deg2rad(theta)))
add(NB, "rotation_2d", "sign error in sin", _rotation_2d_sin_sign)
add(NB, "scaling_2d", "swapped arguments", lambda r, s: T.scaling_2d(s, r))
add(NB, "scaling_2d", "returns a list", lambda r, s: T.scaling_2d(r, s).tolist())
add(NB, "shear_2d", "transposed", lambda x, y: T.shear_2d(x, y).T)
add(NB, "shear_2d", "zero diagonal", lambda x, y: T.shear_2d(x, y) - np.eye(2))
add(
    NB,
    "to_homogeneous",
    "w = 0",
    lambda p: np.concatenate([_arr(p), np.zeros(_arr(p).shape[:-1] + (1,))], axis=-1),
)
add(
    NB,
    "to_homogeneous",
    "w first",
    lambda p: np.concatenate([np.ones(_arr(p).shape[:-1] + (1,)), _arr(p)], axis=-1),
)
add(NB, "from_homogeneous", "drops w without dividing", lambda p: _arr(p)[..., :-1])
add(NB, "from_homogeneous", "keeps the w column", lambda p: _arr(p) / _arr(p)[..., -1:])


def _from_homogeneous_no_check(points):
    p = _arr(points)
    with np.errstate(divide="ignore", invalid="ignore"):
        return p[..., :-1] / p[..., -1:]


add(NB, "from_homogeneous", "no ValueError for w = 0", _from_homogeneous_no_check)
add(NB, "translation_2d", "translation in the bottom row", lambda a, b: T.translation_2d(a, b).T)
add(NB, "translation_2d", "swapped arguments", lambda a, b: T.translation_2d(b, a))


def _rotation_about_reversed(theta, center):
    c = _arr(center)
    r = np.eye(3)
    r[:2, :2] = T.rotation_2d(theta)
    return T.translation_2d(-c[0], -c[1]) @ r @ T.translation_2d(c[0], c[1])


def _rotation_about_origin(theta, center):
    r = np.eye(3)
    r[:2, :2] = T.rotation_2d(theta)
    return r


add(NB, "rotation_about_2d", "T(-c) R T(c): wrong order", _rotation_about_reversed)
add(NB, "rotation_about_2d", "ignores the centre", _rotation_about_origin)
add(
    NB,
    "rotation_about_2d",
    "degrees for radians",
    lambda theta, center: T.rotation_about_2d(np.deg2rad(theta), center),
)
add(NB, "apply", "row vectors: points @ M", lambda m, p: T.apply(_arr(m).T, p))


def _apply_no_divide(matrix, points):
    m, p = _arr(matrix), _arr(points)
    if p.shape[-1] == m.shape[0]:
        return p @ m.T
    d = p.shape[-1]
    return p @ m[:d, :d].T + m[:d, d]


add(NB, "apply", "no division by w", _apply_no_divide)
add(
    NB,
    "apply",
    "linear part only",
    lambda m, p: _arr(p) @ _arr(m)[: _arr(p).shape[-1], : _arr(p).shape[-1]].T,
)
add(NB, "compose", "reversed order", lambda *ms: T.compose(*ms[::-1]))
add(NB, "compose", "only the first two", lambda *ms: T.compose(*ms[:2]))
add(NB, "compose", "entrywise product", lambda *ms: np.prod(np.array(ms), axis=0))

# --- 02 transformations 3D ---

NB = "02_transformations_3d"

add(NB, "translation", "translation in the bottom row", lambda a, b, c: T.translation(a, b, c).T)
add(NB, "translation", "negated", lambda a, b, c: T.translation(-a, -b, -c))
add(NB, "scaling", "3x3, not homogeneous", lambda a, b, c: np.diag([a, b, c]).astype(float))
add(NB, "scaling", "w = 0", lambda a, b, c: np.diag([a, b, c, 0.0]))
add(NB, "rotation_x", "the notes' label: rotates about z", T.rotation_z)
add(NB, "rotation_x", "transposed", lambda t: T.rotation_x(t).T)
add(NB, "rotation_y", "sign error (transposed)", lambda t: T.rotation_y(t).T)
add(NB, "rotation_y", "degrees for radians", lambda t: T.rotation_y(np.deg2rad(t)))
add(NB, "rotation_z", "transposed", lambda t: T.rotation_z(t).T)
add(NB, "rotation_z", "about x instead", T.rotation_x)


def _rodrigues_unnormalized(axis, theta):
    a = _arr(axis)
    c, s = np.cos(theta), np.sin(theta)
    cross = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    m = np.eye(4)
    m[:3, :3] = c * np.eye(3) + s * cross + (1.0 - c) * np.outer(a, a)
    return m


add(NB, "rotation_axis_angle", "axis not normalized", _rodrigues_unnormalized)
add(NB, "rotation_axis_angle", "transposed", lambda a, t: T.rotation_axis_angle(a, t).T)
add(
    NB,
    "rotation_axis_angle",
    "degrees for radians",
    lambda a, t: T.rotation_axis_angle(a, np.deg2rad(t)),
)
add(NB, "change_of_basis", "axes as columns", lambda u, v, n: np.column_stack([u, v, n]) * 1.0)
add(NB, "change_of_basis", "no orthonormality check", lambda u, v, n: np.array([u, v, n]) * 1.0)
add(NB, "normal_matrix", "inverse, not transposed", lambda m: np.linalg.inv(_arr(m)[:3, :3]))
add(NB, "normal_matrix", "the matrix itself", lambda m: _arr(m)[:3, :3].copy())
add(NB, "normal_matrix", "transpose, no inverse", lambda m: _arr(m)[:3, :3].T.copy())


def _kind_translation_not_rigid(m):
    kind = T.transform_kind(m)
    d = _arr(m).shape[0] - 1
    if kind == "rigid" and np.any(_arr(m)[:d, d] != 0):
        return "affine"
    return kind


def _kind_ignores_scale(m):
    m = _arr(m)
    return "projective" if m[-1, -1] != 1.0 else T.transform_kind(m)


add(NB, "transform_kind", "a translation is not rigid", _kind_translation_not_rigid)
add(NB, "transform_kind", "k·M with k != 1 is projective", _kind_ignores_scale)


def _preserves_lecture_table(m):
    answer = T.preserves(m)
    answer["angles"] = T.transform_kind(m) == "rigid"
    return answer


def _preserves_key_typo(m):
    answer = T.preserves(m)
    answer["ratios"] = answer.pop("ratios of distances")
    return answer


add(NB, "preserves", "angles for rigid maps only", _preserves_lecture_table)
add(NB, "preserves", "a misspelt key", _preserves_key_typo)

# --- 03 camera and projection ---

NB = "03_camera_and_projection"
C = camera


def _look_at_no_translation(eye, center, up):
    m = C.look_at(eye, center, up)
    m[:3, 3] = 0.0
    return m


def _look_at_columns(eye, center, up):
    m = C.look_at(eye, center, up)
    m[:3, :3] = m[:3, :3].T.copy()
    return m


def _look_at_forward_z(eye, center, up):
    # z = center − eye: the camera looks down +z (left-handed frame).
    e, c, u = _arr(eye), _arr(center), _arr(up)
    z = (c - e) / np.linalg.norm(c - e)
    x = np.cross(u, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    m = np.eye(4)
    m[:3, :3] = [x, y, z]
    m[:3, 3] = -(m[:3, :3] @ e)
    return m


def _look_at_no_check(eye, center, up):
    try:
        return C.look_at(eye, center, up)
    except ValueError:
        return np.eye(4)


add(NB, "look_at", "no translation", _look_at_no_translation)
add(NB, "look_at", "axes as columns", _look_at_columns)
add(NB, "look_at", "z = center - eye", _look_at_forward_z)
add(NB, "look_at", "no ValueError for a parallel up", _look_at_no_check)


def _perspective_no_check(fovy, aspect, near, far):
    if near == far:
        return np.eye(4)
    return C.perspective(fovy, aspect, near, far)


add(
    NB, "perspective", "fovy in degrees", lambda f, a, n, fa: C.perspective(np.deg2rad(f), a, n, fa)
)
add(NB, "perspective", "aspect inverted", lambda f, a, n, fa: C.perspective(f, 1 / a, n, fa))
add(NB, "perspective", "near and far swapped", lambda f, a, n, fa: C.perspective(f, a, fa, n))
add(NB, "perspective", "no ValueError for near == far", _perspective_no_check)


def _perspective_only_near_far(fovy, aspect, near, far):
    """The notebook's old check: near == far only, so near <= 0 and fovy >= pi pass."""
    if near == far:
        raise ValueError("near == far")
    return C.perspective(min(max(fovy, 1e-6), np.pi - 1e-6), aspect, abs(near) or 1.0, far)


add(NB, "perspective", "checks only near == far", _perspective_only_near_far)


def _orthographic_z_not_flipped(*bounds):
    m = C.orthographic(*bounds)
    m[2, 2] = -m[2, 2]
    return m


def _orthographic_translation_sign(*bounds):
    m = C.orthographic(*bounds)
    m[:3, 3] = -m[:3, 3]
    return m


add(NB, "orthographic", "z not flipped", _orthographic_z_not_flipped)
add(NB, "orthographic", "translation sign", _orthographic_translation_sign)


def _parallel_no_offset(v, q, n):
    m = C.parallel_projection(v, q, n)
    m[:3, 3] = 0.0
    return m


def _parallel_along_normal(v, q, n):
    return C.parallel_projection(n, q, n)


def _parallel_outer_sign(v, q, n):
    v_, n_ = _arr(v), _arr(n)
    m = C.parallel_projection(v, q, n)
    m[:3, :3] += 2 * np.outer(v_, n_)
    return m


add(NB, "parallel_projection", "no (q·n) v column", _parallel_no_offset)
add(NB, "parallel_projection", "projects along n, not v", _parallel_along_normal)
add(NB, "parallel_projection", "+ v nᵀ", _parallel_outer_sign)


def _perspective_projection_identity(q, n):
    m = C.perspective_projection(q, n)
    m[:3, :3] = np.eye(3)
    return m


def _perspective_projection_row_sign(q, n):
    m = C.perspective_projection(q, n)
    m[3, :3] = -m[3, :3]
    return m


add(NB, "perspective_projection", "no (q·n) factor", _perspective_projection_identity)
add(NB, "perspective_projection", "-nᵀ in the last row", _perspective_projection_row_sign)


def _ndc_y_not_flipped(px, py, w, h):
    x, y = C.pixel_to_ndc(px, py, w, h)
    return x, -y


add(NB, "pixel_to_ndc", "y not flipped", _ndc_y_not_flipped)
add(
    NB,
    "pixel_to_ndc",
    "width and height swapped",
    lambda px, py, w, h: C.pixel_to_ndc(px, py, h, w),
)
add(NB, "pixel_to_ndc", "an array, not a pair", lambda *a: np.array(C.pixel_to_ndc(*a)))


def _pixel_y_not_flipped(x, y, w, h):
    return C.ndc_to_pixel(x, -_arr(y), w, h)


def _pixel_off_by_one(x, y, w, h):
    return (_arr(x) + 1) * (w - 1) / 2, (1 - _arr(y)) * (h - 1) / 2


add(NB, "ndc_to_pixel", "y not flipped", _pixel_y_not_flipped)
add(NB, "ndc_to_pixel", "width - 1 (off by one)", _pixel_off_by_one)

# --- 04 picking ---

NB = "04_picking"
P = picking


def _unproject_no_divide(ndc, view, projection):
    inverse = np.linalg.inv(_arr(projection) @ _arr(view))
    pts = np.atleast_2d(_arr(ndc))
    h = np.column_stack([pts, np.ones(len(pts))]) @ inverse.T
    out = h[:, :3]
    return out[0] if _arr(ndc).ndim == 1 else out


add(NB, "unproject", "no division by w", _unproject_no_divide)
add(NB, "unproject", "inverse of view @ projection", lambda ndc, v, p: P.unproject(ndc, p, v))


def _ray_unnormalized(px, py, w, h, view, projection):
    origin, _ = P.pick_ray(px, py, w, h, view, projection)
    x, y = C.pixel_to_ndc(px, py, w, h)
    far = P.unproject([x, y, 1.0], view, projection)
    return origin, far - origin


def _ray_from_eye(px, py, w, h, view, projection):
    origin, direction = P.pick_ray(px, py, w, h, view, projection)
    eye = -_arr(view)[:3, :3].T @ _arr(view)[:3, 3]
    return eye, direction


def _ray_y_not_flipped(px, py, w, h, view, projection):
    return P.pick_ray(px, h - _arr(py), w, h, view, projection)


add(NB, "pick_ray", "direction not normalized", _ray_unnormalized)
add(NB, "pick_ray", "origin at the eye", _ray_from_eye)
add(NB, "pick_ray", "y not flipped", _ray_y_not_flipped)


def _moller_trumbore(origin, direction, triangles, *, strict=False, behind=False):
    """A learner's transcription, with switches for the typical slips."""
    o, d, tri = _arr(origin), _arr(direction), _arr(triangles)
    out = np.full(len(tri), np.inf)
    for k, (v0, v1, v2) in enumerate(tri):
        e1, e2 = v1 - v0, v2 - v0
        p = np.cross(d, e2)
        det = e1 @ p
        if abs(det) < 1e-12:
            continue
        s = o - v0
        u = (s @ p) / det
        q = np.cross(s, e1)
        v = (d @ q) / det
        t = (e2 @ q) / det
        inside = (u > 0 and v > 0 and u + v < 1) if strict else (u >= 0 and v >= 0 and u + v <= 1)
        if inside and (behind or t > 1e-9):
            out[k] = t
    return out


add(NB, "ray_triangle", "edges excluded", lambda o, d, t: _moller_trumbore(o, d, t, strict=True))
add(
    NB,
    "ray_triangle",
    "hits behind the origin",
    lambda o, d, t: _moller_trumbore(o, d, t, behind=True),
)
add(
    NB,
    "ray_triangle",
    "t measured in unit lengths",
    lambda o, d, t: P.ray_triangle(o, _arr(d) / np.linalg.norm(d), t),
)


def _pick_farthest(origin, direction, triangles):
    t = P.ray_triangle(origin, direction, triangles)
    hits = np.flatnonzero(np.isfinite(t))
    if len(hits) == 0:
        return None, float("inf")
    k = int(hits[np.argmax(t[hits])])
    return k, float(t[k])


def _pick_minus_one(origin, direction, triangles):
    index, t = P.pick(origin, direction, triangles)
    return (-1, t) if index is None else (index, t)


def _pick_last_on_ties(origin, direction, triangles):
    t = P.ray_triangle(origin, direction, triangles)
    if not np.any(np.isfinite(t)):
        return None, float("inf")
    k = len(t) - 1 - int(np.argmin(t[::-1]))
    return k, float(t[k])


add(NB, "pick", "farthest hit", _pick_farthest)
add(NB, "pick", "-1 for a miss", _pick_minus_one)
add(NB, "pick", "highest index on ties", _pick_last_on_ties)

# --- 05 triangulation and barycentric ---

NB = "05_triangulation_and_barycentric"
G = polygons

add(NB, "ccw", "clockwise positive", lambda a, b, c: -1.0 * G.ccw(a, b, c))
add(NB, "ccw", "area, not twice the area", lambda a, b, c: G.ccw(a, b, c) / 2)
add(NB, "polygon_area", "unsigned", lambda p: abs(G.polygon_area(p)))


def _area_open_ring(polygon):
    p = _arr(polygon)
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]))


add(NB, "polygon_area", "closing edge missing (off by one)", _area_open_ring)
add(NB, "polygon_area", "twice the area", lambda p: 2 * G.polygon_area(p))


def _in_triangle_strict(p, a, b, c):
    p_ = _arr(p)
    areas = np.stack([G.ccw(p_, b, c), G.ccw(a, p_, c), G.ccw(a, b, p_)], axis=-1)
    inside = np.all(areas > 0, axis=-1) | np.all(areas < 0, axis=-1)
    return bool(inside) if inside.ndim == 0 else inside


def _in_triangle_ccw_only(p, a, b, c):
    p_ = _arr(p)
    areas = np.stack([G.ccw(p_, b, c), G.ccw(a, p_, c), G.ccw(a, b, p_)], axis=-1)
    inside = np.all(areas >= 0, axis=-1)
    return bool(inside) if inside.ndim == 0 else inside


add(NB, "point_in_triangle", "edges excluded", _in_triangle_strict)
add(NB, "point_in_triangle", "counter-clockwise triangles only", _in_triangle_ccw_only)


def _fan(polygon):
    n = len(polygon)
    tris = np.array([[0, i, i + 1] for i in range(1, n - 1)], dtype=np.int64)
    if G.polygon_area(polygon) < 0:
        tris = tris[:, ::-1].copy()
    return tris


def _triangulate_keeps_orientation(polygon):
    tris = G.triangulate(polygon)
    if G.polygon_area(polygon) < 0:
        tris = tris[:, ::-1].copy()
    return tris


add(NB, "triangulate", "a fan (convex polygons only)", _fan)
add(NB, "triangulate", "clockwise triangles for clockwise input", _triangulate_keeps_orientation)
add(NB, "triangulate", "last triangle missing (off by one)", lambda p: G.triangulate(p)[:-1])
add(NB, "triangulate", "float indices", lambda p: G.triangulate(p).astype(float))
# The O(n³) method posing as the O(n²) one is test_the_naive_triangulation_times_out below:
# in process nothing times out, so it runs through the sandbox.


def _barycentric_unsigned(p, a, b, c):
    return np.abs(G.barycentric(p, a, b, c))


def _barycentric_no_check(p, a, b, c):
    try:
        return G.barycentric(p, a, b, c)
    except ValueError:
        return np.full(np.shape(p)[:-1] + (3,), np.nan)


add(NB, "barycentric", "unsigned areas", _barycentric_unsigned)
add(
    NB,
    "barycentric",
    "alpha and beta swapped",
    lambda p, a, b, c: G.barycentric(p, a, b, c)[..., [1, 0, 2]],
)
add(NB, "barycentric", "no ValueError for zero area", _barycentric_no_check)


def _cramer_notes_typo(p, a, b, c):
    w = G.barycentric_cramer(p, a, b, c)
    w[..., 2] = w[..., 0] - w[..., 1] - 1
    return w


add(NB, "barycentric_cramer", "the notes' γ = α − β − 1", _cramer_notes_typo)
add(
    NB,
    "barycentric_cramer",
    "gamma first",
    lambda p, a, b, c: G.barycentric_cramer(p, a, b, c)[..., [2, 0, 1]],
)

# --- 06 colour ---

NB = "06_color"
K = color

add(NB, "intensity_levels", "linear spacing", lambda n, i0: np.linspace(i0, 1.0, n))
add(
    NB,
    "intensity_levels",
    "ratio (1/i0)^(1/n) (off by one)",
    lambda n, i0: i0 * (1 / i0) ** (np.arange(n) / n),
)
add(NB, "gamma_encode", "exponent gamma, not 1/gamma", lambda x, g=2.2: _arr(x) ** g)
add(NB, "gamma_encode", "gamma argument ignored", lambda x, g=2.2: K.gamma_encode(x))
add(NB, "gamma_decode", "exponent 1/gamma", lambda x, g=2.2: _arr(x) ** (1 / g))
add(NB, "gamma_decode", "gamma argument ignored", lambda x, g=2.2: K.gamma_decode(x))
add(NB, "rgb_to_hsv", "hue in [0, 1]", lambda rgb: K.rgb_to_hsv(rgb) * [1 / 360, 1, 1])


def _hsv_s_unscaled(rgb):
    hsv = K.rgb_to_hsv(rgb)
    rgb_ = _arr(rgb)
    hsv[..., 1] = rgb_.max(axis=-1) - rgb_.min(axis=-1)
    return hsv


def _hsv_negative_hue(rgb):
    hsv = K.rgb_to_hsv(rgb)
    hsv[..., 0] = np.where(hsv[..., 0] > 300, hsv[..., 0] - 360, hsv[..., 0])
    return hsv


add(NB, "rgb_to_hsv", "s = max - min", _hsv_s_unscaled)
add(NB, "rgb_to_hsv", "negative hues not wrapped", _hsv_negative_hue)
add(NB, "hsv_to_rgb", "bgr order", lambda hsv: K.hsv_to_rgb(hsv)[..., ::-1].copy())


def _hsl_is_hsv(rgb):
    """The notes' "HSV (aka HSL)": HSV's s and v handed in as HSL's s and l."""
    return K.rgb_to_hsv(rgb)


def _hsl_s_over_max(rgb):
    hsl = K.rgb_to_hsl(rgb)
    hsl[..., 1] = K.rgb_to_hsv(rgb)[..., 1]
    return hsl


def _hsl_no_range_check(rgb):
    rgb_ = np.clip(_arr(rgb), 0.0, 1.0)
    return K.rgb_to_hsl(rgb_)


add(NB, "rgb_to_hsl", "colorsys order (h, l, s)", lambda rgb: K.rgb_to_hsl(rgb)[..., [0, 2, 1]])
add(NB, "rgb_to_hsl", "HSV, the notes' aka", _hsl_is_hsv)
add(NB, "rgb_to_hsl", "saturation (max - min) / max", _hsl_s_over_max)
add(NB, "rgb_to_hsl", "out-of-range colours clipped, no ValueError", _hsl_no_range_check)


def _cmy_without_black(rgb):
    return np.concatenate([1.0 - _arr(rgb), np.zeros(_arr(rgb).shape[:-1] + (1,))], axis=-1)


def _cmyk_black_unguarded(rgb):
    rgb_ = _arr(rgb)
    k = 1.0 - rgb_.max(axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.concatenate([(1.0 - rgb_ - k) / (1.0 - k), k], axis=-1)


def _cmyk_k_from_min(rgb):
    rgb_ = _arr(rgb)
    k = 1.0 - rgb_.min(axis=-1, keepdims=True)
    return np.concatenate([np.clip(1.0 - rgb_ - k, 0, 1), k], axis=-1)


add(NB, "rgb_to_cmyk", "plain CMY, no black ink", _cmy_without_black)
add(NB, "rgb_to_cmyk", "black divides by zero (NaN)", _cmyk_black_unguarded)
add(NB, "rgb_to_cmyk", "k = 1 - min", _cmyk_k_from_min)


def _hsv_to_rgb_sector_shift(hsv):
    h = _arr(hsv).copy()
    h[..., 0] = (h[..., 0] + 60.0) % 360.0
    return K.hsv_to_rgb(h)


add(NB, "hsv_to_rgb", "sector off by one", _hsv_to_rgb_sector_shift)


def _lerp_rgb(c0, c1, t):
    t_ = _arr(t)[..., None]
    return (1 - t_) * _arr(c0) + t_ * _arr(c1)


def _lerp_long_arc(c0, c1, t):
    h0, h1 = K.rgb_to_hsv(c0), K.rgb_to_hsv(c1)
    t_ = _arr(t)[..., None]
    return K.hsv_to_rgb(np.clip((1 - t_) * h0 + t_ * h1, 0, [360, 1, 1]))


add(NB, "lerp_hsv", "interpolates in RGB", _lerp_rgb)
add(NB, "lerp_hsv", "hue not along the shorter arc", _lerp_long_arc)
add(NB, "to_gray", "plain average", lambda rgb: _arr(rgb).mean(axis=-1))
add(NB, "to_gray", "weights in bgr order", lambda rgb: _arr(rgb) @ [0.114, 0.587, 0.299])
add(NB, "to_gray", "Rec. 601 weights", lambda rgb: _arr(rgb) @ [0.299, 0.587, 0.114])
add(NB, "quantize", "floor, not round", lambda x, n: np.floor(_arr(x) * (n - 1)) / (n - 1))
add(
    NB,
    "quantize",
    "levels, not levels - 1 steps",
    lambda x, n: np.clip(np.rint(_arr(x) * n) / n, 0, 1),
)


def _palette_farthest(image, palette):
    d = ((_arr(image)[..., None, :] - _arr(palette)) ** 2).sum(axis=-1)
    return np.argmax(d, axis=-1)


add(NB, "nearest_palette", "farthest colour", _palette_farthest)
add(
    NB,
    "nearest_palette",
    "colours, not indices",
    lambda im, pal: _arr(pal)[K.nearest_palette(im, pal)],
)
add(NB, "to_uint8", "truncates", lambda x: (_arr(x) * 255).astype(np.uint8))
add(NB, "to_uint8", "int64, not uint8", lambda x: K.to_uint8(x).astype(np.int64))
add(
    NB,
    "to_uint8",
    "wraps values outside [0, 1]",
    lambda x: np.rint(_arr(x) * 255).astype(np.int64).astype(np.uint8),
)


def _apply_palette_wraps(indices, palette):
    return _arr(palette)[np.asarray(indices)]


def _median_cut_first_colours(image, n):
    pixels = _arr(image).reshape(-1, 3)
    _, first = np.unique(pixels, axis=0, return_index=True)
    return pixels[np.sort(first)[:n]]


def _median_cut_one_short(image, n):
    palette = K.median_cut(image, n)
    return palette[:-1] if len(palette) > 1 else palette


def _median_cut_grey_ramp(image, n):
    return np.repeat(np.linspace(0, 1, n)[:, None], 3, axis=1)


add(NB, "apply_palette", "negative indices wrap around", _apply_palette_wraps)
add(NB, "apply_palette", "channels reversed", lambda i, p: K.apply_palette(i, p)[..., ::-1].copy())
add(NB, "median_cut", "the first n distinct colours", _median_cut_first_colours)
add(NB, "median_cut", "one colour short", _median_cut_one_short)
add(NB, "median_cut", "a grey ramp", _median_cut_grey_ramp)


def _pack_argb(rgba):
    c = K.to_uint8(rgba).astype(np.uint32)
    return (c[..., 3] << 24) | (c[..., 0] << 16) | (c[..., 1] << 8) | c[..., 2]


add(NB, "pack_rgba", "ARGB order", _pack_argb)
add(
    NB,
    "pack_rgba",
    "truncated channels",
    lambda rgba: K.pack_rgba(np.floor(_arr(rgba) * 255) / 255),
)


def _pack_wraps(rgba):
    c = np.rint(_arr(rgba) * 255).astype(np.int64).astype(np.uint32)
    return (c[..., 0] << 24) | (c[..., 1] << 16) | (c[..., 2] << 8) | c[..., 3]


add(NB, "pack_rgba", "wraps values outside [0, 1]", _pack_wraps)


def _over_premultiplied(src, dst):
    s, d = _arr(src), _arr(dst)
    a = s[..., 3:] + d[..., 3:] * (1 - s[..., 3:])
    c = s[..., :3] * s[..., 3:] + d[..., :3] * d[..., 3:] * (1 - s[..., 3:])
    return np.concatenate([c, a], axis=-1)


def _over_ignores_dst_alpha(src, dst):
    s, d = np.broadcast_arrays(_arr(src), _arr(dst))
    out = s * s[..., 3:] + d * (1 - s[..., 3:])
    out[..., 3] = s[..., 3] + d[..., 3] * (1 - s[..., 3])
    return out


add(NB, "alpha_over", "left premultiplied", _over_premultiplied)
add(NB, "alpha_over", "destination alpha ignored", _over_ignores_dst_alpha)
add(NB, "bayer_matrix", "transposed", lambda n: K.bayer_matrix(n).T.copy())
add(NB, "bayer_matrix", "values 1 .. n²", lambda n: K.bayer_matrix(n) + 1)


def _dither_no_half(gray, levels=2, n=4):
    g = _arr(gray)
    b = K.bayer_matrix(n)
    h, w = g.shape
    threshold = b[np.arange(h)[:, None] % n, np.arange(w) % n] / n**2
    scaled = g * (levels - 1)
    low = np.floor(scaled)
    return np.minimum(low + (scaled - low > threshold), levels - 1) / (levels - 1)


def _dither_bayer_transposed(gray, levels=2, n=4):
    return K.dither_ordered(_arr(gray).T.copy(), levels, n).T.copy()


add(NB, "dither_ordered", "threshold B / n² (no + 0.5)", _dither_no_half)
add(NB, "dither_ordered", "Bayer matrix indexed [x, y]", _dither_bayer_transposed)


def _floyd(gray, levels=2, weights=(7, 3, 5, 1)):
    g = _arr(gray).copy()
    h, w = g.shape
    step = levels - 1
    right, down_left, down, down_right = (x / 16 for x in weights)
    out = np.zeros_like(g)
    for y in range(h):
        for x in range(w):
            new = np.floor(g[y, x] * step + 0.5) / step
            new = min(max(new, 0.0), 1.0)
            err = g[y, x] - new
            out[y, x] = new
            if x + 1 < w:
                g[y, x + 1] += err * right
            if y + 1 < h:
                if x > 0:
                    g[y + 1, x - 1] += err * down_left
                g[y + 1, x] += err * down
                if x + 1 < w:
                    g[y + 1, x + 1] += err * down_right
    return out


add(
    NB,
    "dither_floyd_steinberg",
    "weights 5/16 right, 7/16 down",
    lambda g, n=2: _floyd(g, n, (5, 3, 7, 1)),
)
add(NB, "dither_floyd_steinberg", "no error diffusion", lambda g, n=2: K.quantize(g, n))
add(
    NB,
    "dither_floyd_steinberg",
    "error to one side only",
    lambda g, n=2: _floyd(g, n, (16, 0, 0, 0)),
)


def _halftone_floor(gray, cell=3):
    g = _arr(gray)
    return K.halftone(np.floor(g * cell * cell) / (cell * cell), cell)


add(NB, "halftone", "k = floor(g·cell²)", _halftone_floor)
add(
    NB,
    "halftone",
    "grey values, not dots",
    lambda g, cell=3: np.kron(_arr(g), np.ones((cell, cell))),
)
add(NB, "halftone", "one pixel per pixel", lambda g, cell=3: K.quantize(g, 2))

# --- 07 illumination ---

NB = "07_illumination"
L = illumination


def _reflect_unnormalized(l, n):  # noqa: E741
    l_, n_ = _arr(l), _arr(n)
    return 2 * np.sum(n_ * l_, axis=-1, keepdims=True) * n_ - l_


add(NB, "reflect", "normal not normalized", _reflect_unnormalized)
add(NB, "reflect", "sign: l - 2(n·l)n", lambda l, n: -L.reflect(l, n))  # noqa: E741


def _unit(x):
    x = _arr(x)
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


def _phong(
    n,
    light,
    v,
    ia,
    i_d,
    is_,
    ka,
    kd,
    ks,
    f,
    ke=0.0,
    f_att=1.0,
    *,
    clamp=True,
    gate=True,
    norm=True,
    att_all=False,
):
    if norm:
        n, light, v = _unit(n), _unit(light), _unit(v)
    n, light, v = _arr(n), _arr(light), _arr(v)
    ln = np.sum(light * n, axis=-1)
    r = 2 * ln[..., None] * n - light
    vr = np.sum(v * r, axis=-1)
    diffuse = np.maximum(ln, 0) if clamp else ln
    specular = np.maximum(vr, 0) ** f if clamp else np.abs(vr) ** f * np.sign(vr)
    if gate:
        specular = np.where(ln > 0, specular, 0.0)
    terms = [_arr(x) for x in (ia, i_d, is_, ka, kd, ks, ke)]
    f_att = _arr(f_att)
    if any(t.ndim for t in terms):
        diffuse, specular, f_att = diffuse[..., None], specular[..., None], f_att[..., None]
    ia, i_d, is_, ka, kd, ks, ke = terms
    lit = i_d * kd * diffuse + is_ * ks * specular
    if att_all:
        return np.asarray(f_att * (ke + ia * ka + lit))
    return np.asarray(ke + ia * ka + f_att * lit)


add(NB, "phong_intensity", "no max(0, ·)", lambda *a, **k: _phong(*a, **k, clamp=False))
add(NB, "phong_intensity", "specular where l·n <= 0", lambda *a, **k: _phong(*a, **k, gate=False))
add(NB, "phong_intensity", "vectors not normalized", lambda *a, **k: _phong(*a, **k, norm=False))
add(
    NB,
    "phong_intensity",
    "attenuates ambient and emission too",
    lambda *a, **k: _phong(*a, **k, att_all=True),
)


def _attenuation_no_min(d, constant=0.0, linear=0.0, quadratic=1.0):
    d = _arr(d)
    with np.errstate(divide="ignore"):
        return 1.0 / (constant + linear * d + quadratic * d * d)


add(NB, "attenuation", "no min(1, ·)", _attenuation_no_min)
add(
    NB,
    "attenuation",
    "1/d by default",
    lambda d, constant=0.0, linear=1.0, quadratic=0.0: L.attenuation(
        d, constant, linear, quadratic
    ),
)

# --- 08 shading ---

NB = "08_shading"
S = shading


def _face_normals_unnormalized(vertices, faces):
    v, f = _arr(vertices), np.asarray(faces)
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    cross = np.cross(b - a, c - a)
    if np.any(np.linalg.norm(cross, axis=1) == 0):
        raise ValueError("zero area")
    return cross


add(NB, "face_normals", "not normalized", _face_normals_unnormalized)
add(NB, "face_normals", "left-hand rule", lambda v, f: -S.face_normals(v, f))
add(
    NB,
    "vertex_normals",
    "weighting ignored (uniform)",
    lambda v, f, w="angle": S.vertex_normals(v, f, "uniform"),
)


def _vertex_normals_swapped(v, f, w="angle"):
    swap = {"area": "inverse_area", "inverse_area": "area"}
    return S.vertex_normals(v, f, swap.get(w, w))


def _vertex_normals_sum_unnormalized(v, f, w="angle"):
    n = S.vertex_normals(v, f, w)
    counts = np.bincount(np.asarray(f).ravel(), minlength=len(v))
    return n * counts[:, None]


add(NB, "vertex_normals", "area and inverse area swapped", _vertex_normals_swapped)
add(NB, "vertex_normals", "not normalized", _vertex_normals_sum_unnormalized)


def _vertex_normals_nan_for_unused(v, f, w="angle"):
    """The old solution: a vertex in no face gets 0 / 0, NaN, instead of a ValueError."""
    used = np.unique(np.asarray(f))
    normals = np.full((len(v), 3), np.nan)
    remap = np.full(len(v), -1)
    remap[used] = np.arange(len(used))
    normals[used] = S.vertex_normals(_arr(v)[used], remap[np.asarray(f)], w)
    return normals


add(NB, "vertex_normals", "NaN for a vertex in no face", _vertex_normals_nan_for_unused)
add(NB, "backface_mask", "keeps the back faces", lambda v, f, e: ~S.backface_mask(v, f, e))


def _backface_from_origin(vertices, faces, eye):
    n = S.face_normals(vertices, faces)
    return n @ _arr(eye) > 0


add(NB, "backface_mask", "eye · n, not (eye - a) · n", _backface_from_origin)
add(
    NB,
    "interpolate",
    "weights reversed",
    lambda values, bary: S.interpolate(values, _arr(bary)[..., ::-1]),
)
add(
    NB,
    "interpolate",
    "weights ignored (mean)",
    lambda values, bary: S.interpolate(values, np.full(np.shape(bary), 1 / 3)),
)

# --- 09 textures ---

NB = "09_textures"
X = textures


def _cylindrical_unwrapped(points, height):
    p = _arr(points)
    return np.column_stack([np.arctan2(p[:, 1], p[:, 0]) / (2 * np.pi), p[:, 2] / height])


add(NB, "cylindrical_uv", "theta in (-pi, pi]", _cylindrical_unwrapped)
add(NB, "cylindrical_uv", "v = z, not z / height", lambda p, h: X.cylindrical_uv(p, 1.0))


def _spherical_from_north(points):
    uv = X.spherical_uv(points)
    uv[:, 1] = 1.0 - uv[:, 1]
    return uv


add(NB, "spherical_uv", "v from the north pole", _spherical_from_north)
add(NB, "spherical_uv", "u and v swapped", lambda p: X.spherical_uv(p)[:, ::-1].copy())


def _weights_times_w(bary, w):
    scaled = _arr(bary) * _arr(w)
    return scaled / scaled.sum(axis=-1, keepdims=True)


def _weights_unchecked(bary, w):
    scaled = _arr(bary) / np.where(_arr(w) == 0, 1.0, _arr(w))
    return scaled / scaled.sum(axis=-1, keepdims=True)


add(NB, "perspective_weights", "screen weights as they are (affine)", lambda b, w: _arr(b))
add(NB, "perspective_weights", "times w instead of over w", _weights_times_w)
add(NB, "perspective_weights", "not normalized", lambda b, w: _arr(b) / _arr(w))
add(NB, "perspective_weights", "no error for w <= 0", _weights_unchecked)


def _v_flipped(uv):
    return _arr(uv) * [1.0, -1.0] + [0.0, 1.0]


add(
    NB,
    "sample_nearest",
    "v not flipped (row 0 at v = 0)",
    lambda t, uv, wrap="repeat": X.sample_nearest(t, _v_flipped(uv), wrap),
)
add(
    NB,
    "sample_nearest",
    "wrap ignored",
    lambda t, uv, wrap="repeat": X.sample_nearest(t, uv, "repeat"),
)
add(NB, "sample_nearest", "bilinear instead", X.sample_bilinear)


def _bilinear_no_half_texel(texture, uv, wrap="repeat"):
    t = _arr(texture)
    shift = 0.5 / np.array([t.shape[1], -t.shape[0]])
    return X.sample_bilinear(t, _arr(uv) + shift, wrap)


add(NB, "sample_bilinear", "texel centres at integers", _bilinear_no_half_texel)
add(
    NB,
    "sample_bilinear",
    "wrap ignored",
    lambda t, uv, wrap="repeat": X.sample_bilinear(t, uv, "clamp"),
)
add(NB, "sample_bilinear", "nearest instead", X.sample_nearest)
add(NB, "mipmaps", "stops before 1x1", lambda t: X.mipmaps(t)[:-1] if len(X.mipmaps(t)) > 1 else [])


def _mipmaps_subsampled(texture):
    levels = [_arr(texture)]
    while levels[-1].shape[0] > 1 or levels[-1].shape[1] > 1:
        levels.append(
            levels[-1][
                :: 2 if levels[-1].shape[0] > 1 else 1, :: 2 if levels[-1].shape[1] > 1 else 1
            ]
        )
    return levels


add(NB, "mipmaps", "subsampled, not averaged", _mipmaps_subsampled)


def _mip_level_no_clamp(dx, dy, size):
    scale = np.broadcast_to(_arr(size), (2,))
    rho = np.maximum(
        np.linalg.norm(_arr(dx) * scale, axis=-1), np.linalg.norm(_arr(dy) * scale, axis=-1)
    )
    return np.log2(rho)


def _mip_level_smaller(dx, dy, size):
    scale = np.broadcast_to(_arr(size), (2,))
    rho = np.minimum(
        np.linalg.norm(_arr(dx) * scale, axis=-1), np.linalg.norm(_arr(dy) * scale, axis=-1)
    )
    return np.maximum(np.log2(rho), 0.0)


add(NB, "mip_level", "no max(0, ·)", _mip_level_no_clamp)
add(NB, "mip_level", "the smaller footprint", _mip_level_smaller)
add(NB, "mip_level", "rho, not log2(rho)", lambda dx, dy, size: 2.0 ** X.mip_level(dx, dy, size))
add(
    NB,
    "sample_trilinear",
    "nearest level, no blend",
    lambda lv, uv, lam, **k: X.sample_trilinear(lv, uv, np.rint(lam), **k),
)
add(NB, "sample_trilinear", "level 0 only", lambda lv, uv, lam, **k: X.sample_bilinear(lv[0], uv))


def _bump_y_along_rows(height, strength=1.0):
    n = X.bump_normals(height, strength)
    n[..., 1] = -n[..., 1]
    return n


def _bump_unnormalized(height, strength=1.0):
    n = X.bump_normals(height, strength)
    return n / n[..., 2:]


add(NB, "bump_normals", "y along the rows", _bump_y_along_rows)
add(NB, "bump_normals", "not normalized", _bump_unnormalized)
add(
    NB,
    "displace",
    "normals not normalized",
    lambda v, n, h: _arr(v) + _arr(h)[..., None] * _arr(n) if np.ndim(h) else _arr(v) + h * _arr(n),
)
add(NB, "displace", "moved inwards", lambda v, n, h: X.displace(v, n, -_arr(h)))


def _sphere_map_no_plus_one(directions):
    r = _unit(directions)
    m = 2 * np.linalg.norm(r, axis=-1, keepdims=True)
    return r[..., :2] / m + 0.5


def _sphere_map_unnormalized(directions):
    r = _arr(directions)
    m = 2 * np.sqrt(r[..., 0:1] ** 2 + r[..., 1:2] ** 2 + (r[..., 2:3] + 1) ** 2)
    return r[..., :2] / m + 0.5


add(NB, "sphere_map_uv", "m without the + 1", _sphere_map_no_plus_one)
add(NB, "sphere_map_uv", "directions not normalized", _sphere_map_unnormalized)


def _billboard_backwards(position, eye, up):
    m = X.billboard(position, eye, up)
    m[:3, 0] = -m[:3, 0]
    m[:3, 2] = -m[:3, 2]
    return m


def _billboard_raw_up(position, eye, up):
    p, e, u = _arr(position), _arr(eye), _arr(up)
    forward = _unit(e - p)
    right = _unit(np.cross(u, forward))
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = right, _unit(u), forward, p
    return m


add(NB, "billboard", "faces away from the eye", _billboard_backwards)
add(NB, "billboard", "up not made perpendicular", _billboard_raw_up)


def _light(albedo, light_map):
    """The light map broadcast against the albedo: grey maps light every channel."""
    lm = _arr(light_map)
    return lm[..., None] if lm.ndim < np.ndim(albedo) else lm


add(NB, "apply_light_map", "not clipped", lambda a, lm: _arr(a) * _light(a, lm))
add(
    NB,
    "apply_light_map",
    "added, not multiplied",
    lambda a, lm: np.clip(_arr(a) + _light(a, lm), 0, 1),
)

# --- 10 visible surfaces ---

NB = "10_visible_surfaces"
V = visibility

add(NB, "painters_order", "nearest first", lambda t: V.painters_order(t)[::-1].copy())
add(
    NB,
    "painters_order",
    "sorted by +z (nearest first)",
    lambda t: np.argsort(-_arr(t)[:, :, 2].min(axis=1), kind="stable"),
)


def _overlaps_z_only(triangles):
    z = _arr(triangles)[:, :, 2]
    lo, hi = z.min(axis=1), z.max(axis=1)
    pairs = [
        (i, j)
        for i, j in itertools.combinations(range(len(z)), 2)
        if lo[i] < hi[j] and lo[j] < hi[i]
    ]
    return np.array(pairs, dtype=np.int64).reshape(-1, 2)


add(NB, "depth_overlaps", "z-extents only, no screen test", _overlaps_z_only)
add(NB, "depth_overlaps", "pairs as (j, i)", lambda t: V.depth_overlaps(t)[:, ::-1].copy())


def _zbuffer_greater(triangles, colors, width, height):
    t = _arr(triangles).copy()
    t[:, :, 2] = -t[:, :, 2]
    image, depth = V.zbuffer(t, colors, width, height)
    return image, -depth


def _zbuffer_flat(triangles, colors, width, height):
    c = _arr(colors)
    return V.zbuffer(triangles, c[:, 0] if c.ndim == 3 else c, width, height)


def _zbuffer_last_wins(triangles, colors, width, height):
    t = _arr(triangles).copy()
    t[:, :, 2] = np.arange(len(t), 0, -1)[:, None] / (len(t) + 1)
    return V.zbuffer(t, colors, width, height)


add(NB, "zbuffer", "greater depth wins", _zbuffer_greater)
add(NB, "zbuffer", "first vertex colour only", _zbuffer_flat)
add(NB, "zbuffer", "no depth test (last drawn wins)", _zbuffer_last_wins)
add(NB, "scanline_render", "farthest wins", lambda t, c, w, h: _zbuffer_greater(t, c, w, h)[0])
add(
    NB,
    "scanline_render",
    "no depth test (last drawn wins)",
    lambda t, c, w, h: _zbuffer_last_wins(t, c, w, h)[0],
)
add(
    NB,
    "scanline_render",
    "a z-buffer posing as scan line",
    lambda t, c, w, h: V.zbuffer(t, c, w, h)[0],
)


def _spans_from_zbuffer(triangles, y, width):
    """A z-buffer posing as scan line: the runs of one row of a z-buffer of triangle ids."""
    t = _arr(triangles)
    ids = np.zeros((len(t), 3))
    ids[:, 0] = (np.arange(len(t)) + 1) / (len(t) + 1)
    height = max(int(y) + 1, 1)
    row = V.zbuffer(t, ids, width, height)[0][int(y), :, 0] if y >= 0 else np.zeros(width)
    winner = np.rint(row * (len(t) + 1)).astype(np.int64) - 1
    cuts = np.flatnonzero(np.diff(winner)) + 1
    starts, ends = np.r_[0, cuts], np.r_[cuts, width]
    rows = [(a, b, winner[a]) for a, b in zip(starts, ends, strict=True) if winner[a] >= 0]
    return np.array(rows, dtype=np.int64).reshape(-1, 3)


def _spans_merged(triangles, y, width):
    spans = V.scanline_spans(triangles, y, width)
    keep = np.ones(len(spans), dtype=bool)
    merged = spans.copy()
    for k in range(1, len(spans)):
        last = np.flatnonzero(keep[:k])[-1]
        if merged[last, 2] == spans[k, 2] and merged[last, 1] == spans[k, 0]:
            merged[last, 1] = spans[k, 1]
            keep[k] = False
    return merged[keep]


def _spans_farthest(triangles, y, width):
    t = _arr(triangles).copy()
    t[:, :, 2] = -t[:, :, 2]
    return V.scanline_spans(t, y, width)


add(NB, "scanline_spans", "a z-buffer posing as scan line", _spans_from_zbuffer)
add(NB, "scanline_spans", "pieces of one winner merged", _spans_merged)
add(NB, "scanline_spans", "farthest wins", _spans_farthest)


def _bsp_no_split(segments, eye):
    """Each segment whole, ordered by the BSP traversal of its first piece."""
    pieces, sources = V.bsp_order(segments, eye)
    first = sorted(set(sources.tolist()), key=sources.tolist().index)
    return [np.array(segments[k], dtype=float) for k in first], np.array(first, dtype=np.int64)


def _bsp_front_to_back(segments, eye):
    pieces, sources = V.bsp_order(segments, eye)
    return pieces[::-1], sources[::-1].copy()


def _bsp_node_first(segments, eye):
    """The node painted before its far side: node, far subtree, near subtree."""
    eye = _arr(eye)
    out: list = []

    def walk(node):
        if node is None:
            return
        d = node.polygon[1] - node.polygon[0]
        n = np.array([-d[1], d[0]])
        in_front = eye @ n > n @ node.polygon[0]
        far, near = (node.back, node.front) if in_front else (node.front, node.back)
        out.append(node)
        walk(far)
        walk(near)

    walk(V.bsp_build(segments))
    return [node.polygon for node in out], np.array([node.source for node in out], dtype=np.int64)


add(NB, "bsp_order", "straddlers not split", _bsp_no_split)
add(NB, "bsp_order", "front to back", _bsp_front_to_back)
add(NB, "bsp_order", "node before its far side", _bsp_node_first)


def _clip_near(polygon, distance=None, ties_cross=False, t_from_end=False):
    """Sutherland-Hodgman against z = -w, with one of a learner's slips switched on."""
    p = _arr(polygon)
    d = p[:, 2] + p[:, 3] if distance is None else distance(p)
    out = []
    for k in range(len(p)):
        s, e, ds, de = p[k - 1], p[k], d[k - 1], d[k]
        crosses = (ds >= 0) != (de >= 0) if ties_cross else ds * de < 0
        if crosses:
            t = de / (de - ds) if t_from_end else ds / (ds - de)
            out.append(s + t * (e - s))
        if de >= 0:
            out.append(e)
    return np.array(out).reshape(-1, 4) if len(out) >= 3 else np.empty((0, 4))


def _clip_near_drop_only(polygon):
    p = _arr(polygon)
    kept = p[p[:, 2] + p[:, 3] >= 0]
    return kept if len(kept) >= 3 else np.empty((0, 4))


add(NB, "clip_polygon_near", "vertices behind dropped, no crossings", _clip_near_drop_only)
add(NB, "clip_polygon_near", "t from the wrong end", lambda p: _clip_near(p, t_from_end=True))
add(
    NB,
    "clip_polygon_near",
    "a vertex on the plane emitted twice",
    lambda p: _clip_near(p, ties_cross=True),
)
add(
    NB,
    "clip_polygon_near",
    "tested after the divide (z / w >= -1)",
    lambda p: _clip_near(p, distance=lambda q: q[:, 2] / q[:, 3] + 1),
)
add(NB, "clip_polygon_near", "winding reversed", lambda p: V.clip_polygon_near(p)[::-1].copy())

# --- 11 rasterization ---

NB = "11_rasterization"
R = rasterization


def _dda(x0, y0, x1, y1, *, rounding=np.floor, offset=0.5, sort=False, x_major=False):
    if sort and (x1, y1) < (x0, y0):
        x0, y0, x1, y1 = x1, y1, x0, y0
    dx, dy = x1 - x0, y1 - y0
    steps = max(abs(dx), abs(dy)) if not x_major else abs(dx)
    if steps == 0:
        return np.array([[x0, y0]], dtype=np.int64)
    i = np.arange(steps + 1)
    x = rounding(x0 + dx * i / steps + offset)
    y = rounding(y0 + dy * i / steps + offset)
    return np.column_stack([x, y]).astype(np.int64)


add(NB, "line_dda", "truncates, no rounding", lambda *a: _dda(*a, offset=0.0))
add(NB, "line_dda", "always from the left endpoint", lambda *a: _dda(*a, sort=True))
add(NB, "line_dda", "x-major even for steep lines", lambda *a: _dda(*a, x_major=True))


def _midpoint_ties_towards_start(x0, y0, x1, y1):
    """The first-octant rule d <= 0 → E carried to every octant by symmetry."""
    pixels = R.line_midpoint(x0, y0, x1, y1)
    dx, dy = x1 - x0, y1 - y0
    major = 0 if abs(dx) >= abs(dy) else 1
    a = abs(dx) if major == 0 else abs(dy)
    b = abs(dy) if major == 0 else abs(dx)
    sign = np.sign(dy if major == 0 else dx)
    out = pixels.copy()
    if a == 0:
        return out
    i = np.arange(a + 1)
    # Offset along the minor axis, rounded half towards the start.
    minor = np.ceil(i * b / a - 0.5).astype(np.int64)
    out[:, 1 - major] = (y0 if major == 0 else x0) + sign * minor
    return out


add(NB, "line_midpoint", "tie towards the start (not swap-symmetric)", _midpoint_ties_towards_start)
add(NB, "line_midpoint", "reversed order", lambda *a: R.line_midpoint(*a)[::-1].copy())
add(NB, "line_midpoint", "DDA rounding (ties up)", R.line_dda)


def _circle_one_octant(cx, cy, r):
    pixels = R.circle_midpoint(cx, cy, r)
    rel = pixels - [cx, cy]
    keep = (rel[:, 0] >= 0) & (rel[:, 1] >= rel[:, 0])
    return pixels[keep]


def _circle_duplicates(cx, cy, r):
    pixels = R.circle_midpoint(cx, cy, r)
    return np.concatenate([pixels, pixels[:1]])


add(NB, "circle_midpoint", "one octant, no symmetry", _circle_one_octant)
add(NB, "circle_midpoint", "octant ends repeated", _circle_duplicates)
add(NB, "circle_midpoint", "radius off by one", lambda cx, cy, r: R.circle_midpoint(cx, cy, r + 1))


def _clip_nan_for_miss(*args):
    out = R.clip_line(*args)
    return np.full(4, np.nan) if out is None else out


add(NB, "clip_line", "NaNs instead of None", _clip_nan_for_miss)
add(
    NB,
    "clip_line",
    "rounded endpoints",
    lambda *a: None if R.clip_line(*a) is None else np.round(R.clip_line(*a)),
)
add(
    NB,
    "clip_line",
    "endpoints swapped",
    lambda *a: None if R.clip_line(*a) is None else R.clip_line(*a)[[2, 3, 0, 1]],
)


def _clipped_redrawn(x0, y0, x1, y1, *window):
    """The lecture's warning: round the clipped endpoints and draw a new line between them."""
    ends = R.clip_line(x0, y0, x1, y1, *window)
    if ends is None:
        return np.empty((0, 2), dtype=np.int64)
    return R.line_midpoint(*(int(v) for v in np.floor(ends + 0.5)))


def _clipped_x_only(x0, y0, x1, y1, xmin, ymin, xmax, ymax):
    pixels = R.line_midpoint(x0, y0, x1, y1)
    return pixels[(pixels[:, 0] >= xmin) & (pixels[:, 0] <= xmax)]


add(NB, "line_midpoint_clipped", "redrawn between the rounded clipped ends", _clipped_redrawn)
add(NB, "line_midpoint_clipped", "clipped in x only", _clipped_x_only)
add(
    NB,
    "line_midpoint_clipped",
    "reversed order",
    lambda *a: R.line_midpoint_clipped(*a)[::-1].copy(),
)


def _fill_nonzero(vertices, width, height):
    """Nonzero winding instead of odd parity, by the winding number at each centre."""
    v = _arr(vertices)
    ys, xs = np.mgrid[0:height, 0:width]
    winding = np.zeros((height, width), dtype=np.int64)
    for (ax, ay), (bx, by) in zip(v, np.roll(v, -1, axis=0), strict=True):
        up = (ay <= ys) & (by > ys)
        down = (by <= ys) & (ay > ys)
        side = (bx - ax) * (ys - ay) - (xs - ax) * (by - ay)
        winding += (up & (side > 0)).astype(np.int64) - (down & (side < 0)).astype(np.int64)
    return winding != 0


def _fill_y_up(vertices, width, height):
    return R.fill_polygon(vertices, width, height)[::-1].copy()


add(NB, "fill_polygon", "nonzero winding, not odd parity", _fill_nonzero)
add(NB, "fill_polygon", "y up (rows flipped)", _fill_y_up)
add(NB, "fill_polygon", "width and height swapped", lambda v, w, h: R.fill_polygon(v, h, w))


def _triangle_weights_rotated(a, b, c, width, height):
    pixels, weights = R.fill_triangle(a, b, c, width, height)
    return pixels, weights[:, [1, 2, 0]].copy()


def _triangle_yx(a, b, c, width, height):
    pixels, weights = R.fill_triangle(a, b, c, width, height)
    return pixels[:, ::-1].copy(), weights


add(NB, "fill_triangle", "weights for (b, c, a)", _triangle_weights_rotated)
add(NB, "fill_triangle", "pixels as (y, x)", _triangle_yx)


# --- 12 your renderer ---

NB = "12_your_renderer"
P = pipeline


def _window_no_divide(clip, width, height):
    c = _arr(clip)
    return render.viewport(c[:, :3], width, height)


def _window_y_up(clip, width, height):
    window = P.to_window(clip, width, height)
    window[:, 1] = height - window[:, 1]
    return window


def _window_ndc_depth(clip, width, height):
    window = P.to_window(clip, width, height)
    window[:, 2] = 2.0 * window[:, 2] - 1.0
    return window


def _window_any_w(clip, width, height):
    c = _arr(clip)
    return render.viewport(c[:, :3] / c[:, 3:], width, height)


add(NB, "to_window", "no perspective divide", _window_no_divide)
add(NB, "to_window", "y up (no flip)", _window_y_up)
add(NB, "to_window", "depth left in [-1, 1]", _window_ndc_depth)
add(NB, "to_window", "divides by w <= 0 instead of raising", _window_any_w)


def _clip_values_of_nearest_corner(clip, values):
    polygon, _ = visibility.clip_triangle_near(clip, values)
    c, v = _arr(clip), _arr(values)
    nearest = np.argmin(np.abs(polygon[:, None, :] - c[None]).sum(axis=2), axis=1)
    return polygon, v[nearest] if len(polygon) else np.empty((0, v.shape[1]))


def _clip_values_after_divide(clip, values):
    """The values blended by where the vertex lands after the divide by w (wrong)."""
    polygon, _ = visibility.clip_triangle_near(clip, values)
    c, v = _arr(clip), _arr(values)
    if not len(polygon):
        return polygon, np.empty((0, v.shape[1]))
    ndc, corners = polygon[:, :3] / polygon[:, 3:], c[:, :3] / c[:, 3:]
    system = np.vstack([corners.T, np.ones(3)])
    blend = np.linalg.lstsq(system, np.vstack([ndc.T, np.ones(len(ndc))]), rcond=None)[0].T
    return polygon, blend @ v


def _clip_unchecked(clip, values):
    c, v = _arr(clip), _arr(values)
    if len(v) != 3:
        return c, v
    return visibility.clip_triangle_near(c, v)


add(NB, "clip_triangle_near", "values of the nearest corner", _clip_values_of_nearest_corner)
add(NB, "clip_triangle_near", "values blended after the divide", _clip_values_after_divide)
add(NB, "clip_triangle_near", "no check of the values' shape", _clip_unchecked)


def _solution_stage_swapped(**stages):
    """The solution's render_scene with some of its stages replaced (its globals changed)."""

    def render_scene(*args, **kwargs):
        from tests.grader.test_solutions_agree import solution_namespace

        original = solution_namespace(NB)["render_scene"]
        swapped = types.FunctionType(
            original.__code__,
            {**original.__globals__, **stages},
            original.__name__,
            original.__defaults__,
            original.__closure__,
        )
        swapped.__kwdefaults__ = original.__kwdefaults__
        return swapped(*args, **kwargs)

    return render_scene


def _window_far_first(clip, width, height):
    window = P.to_window(clip, width, height)
    window[:, 2] = 1.0 - window[:, 2]
    return window


def _drop_crossing(clip, values):
    c, v = _arr(clip), _arr(values)
    if np.any(c[:, 2] + c[:, 3] < 0):
        return np.empty((0, 4)), np.empty((0, v.shape[1]))
    return c, v


add(
    NB,
    "render_scene",
    "affine texture coordinates (screen weights)",
    _solution_stage_swapped(perspective_weights=lambda bary, w: _arr(bary)),
)
add(
    NB,
    "render_scene",
    "no near-plane clip (divides by w < 0)",
    _solution_stage_swapped(
        clip_triangle_near=lambda clip, values: (_arr(clip), _arr(values)),
        to_window=_window_any_w,
    ),
)
add(
    NB,
    "render_scene",
    "triangles crossing the near plane dropped",
    _solution_stage_swapped(clip_triangle_near=_drop_crossing),
)
add(
    NB,
    "render_scene",
    "depth test the wrong way round (farthest wins)",
    _solution_stage_swapped(to_window=_window_far_first),
)


# --- The tests ---


def _rounds(notebook: str) -> list[dict[str, Mutation]]:
    """Round k: the k-th mutation of every question of the notebook."""
    by_question: dict[str, list[Mutation]] = defaultdict(list)
    for m in MUTATIONS:
        if m.notebook == notebook:
            by_question[m.question].append(m)
    depth = max((len(ms) for ms in by_question.values()), default=0)
    return [{q: ms[k] for q, ms in by_question.items() if k < len(ms)} for k in range(depth)]


@cache
def _round_result(notebook: str, k: int):
    namespace = dict(reference_namespace(notebook))
    for question, m in _rounds(notebook)[k].items():
        namespace[question] = m.function
    return run_suite(notebook, NamespaceSubmission(namespace))


def _round_of(m: Mutation) -> int:
    for k, round_ in enumerate(_rounds(m.notebook)):
        if round_.get(m.question) is m:
            return k
    raise LookupError(m)


@pytest.mark.parametrize(
    "m", MUTATIONS, ids=[f"{m.notebook[:2]}-{m.question}-{m.bug}" for m in MUTATIONS]
)
def test_mutation_loses_points(m):
    result = _round_result(m.notebook, _round_of(m))
    assert result.error is None
    question = result.question(m.question)
    assert question.score < question.points, f"{m.question} kept full marks with: {m.bug}"


def _cramer_by_solve(p, a, b, c):
    """A correct barycentric_cramer by np.linalg.solve: a zero-area triangle raises
    LinAlgError, which is a ValueError."""
    p_, a_, b_, c_ = (_arr(x) for x in (p, a, b, c))
    system = np.vstack([np.column_stack([a_, b_, c_]), np.ones(3)])
    points = np.atleast_2d(p_)
    right = np.column_stack([points, np.ones(len(points))])
    weights = np.linalg.solve(system, right.T).T
    return weights[0] if p_.ndim == 1 else weights


def test_an_exception_subclassing_the_expected_one_keeps_full_marks():
    with pytest.raises(np.linalg.LinAlgError, match="Singular matrix"):
        _cramer_by_solve([0.5, 0.5], [0, 0], [1, 1], [2, 2])
    notebook = "05_triangulation_and_barycentric"
    namespace = dict(reference_namespace(notebook))
    namespace["barycentric_cramer"] = _cramer_by_solve
    result = run_suite(notebook, NamespaceSubmission(namespace))
    question = result.question("barycentric_cramer")
    assert [c.message for c in question.cases if not c.passed] == []
    assert question.score == question.points


def test_a_clipped_polygon_walked_from_another_vertex_keeps_full_marks():
    """Where Sutherland-Hodgman's walk starts does not change the polygon: any rotation passes."""
    notebook = "10_visible_surfaces"
    namespace = dict(reference_namespace(notebook))
    namespace["clip_polygon_near"] = lambda p: np.roll(visibility.clip_polygon_near(p), 1, axis=0)
    result = run_suite(notebook, NamespaceSubmission(namespace), questions=["clip_polygon_near"])
    question = result.question("clip_polygon_near")
    assert [c.message for c in question.cases if not c.passed] == []
    assert question.score == question.points


@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_every_question_has_a_mutation(notebook):
    mutated = {m.question for m in MUTATIONS if m.notebook == notebook}
    questions = {q.question for q in reference_result(notebook).questions}
    assert questions <= mutated, sorted(questions - mutated)
    assert mutated <= questions, sorted(mutated - questions)


@pytest.mark.slow
def test_the_naive_triangulation_times_out_on_the_horseshoe():
    """``return triangulate_naive(polygon)`` in the solution notebook, graded behind the sandbox.

    In process nothing times out, so this mutant is graded as ``grader grade`` grades: the
    notebook's cells in a sandboxed child with the default 10 s limit per call. The O(n³)
    method finishes every small case and runs out of time on the horseshoe (about a minute
    of CPU there), which costs the question that case.
    """
    from grader import notebook as notebook_reader
    from grader.isolation import DEFAULT_TIMEOUT
    from grader.notebook import Cell
    from grader.proxy import SandboxSubmission
    from grader.questions.q05_triangulation_and_barycentric import HORSESHOE_N
    from tests.grader.test_course import ROOT

    notebook = "05_triangulation_and_barycentric"
    loaded = notebook_reader.load(ROOT / "solutions" / f"{notebook}.ipynb", NOTEBOOKS)
    naive = "def triangulate(polygon):\n    return triangulate_naive(polygon)\n"
    cells = [*loaded.cells, Cell(len(loaded.cells) + 1, naive)]
    with SandboxSubmission(cells) as submission:
        result = run_suite(notebook, submission, questions=["triangulate"])
    question = result.question("triangulate")
    failed = {c.case: c.message for c in question.cases if not c.passed}
    assert list(failed) == [f"test_triangulate[horseshoe {HORSESHOE_N} (time)]"], failed
    assert f"timed out after {DEFAULT_TIMEOUT:g} s" in next(iter(failed.values()))
    assert question.score < question.points
