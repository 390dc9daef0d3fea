"""The Phong illumination model and its extensions.

The lecture's local model sets the intensity of a surface point from the
light and the material::

    I = I_a k_a + I_d k_d (l·n) + I_s k_s (v·r)^f

with unit vectors n (normal), l (towards the light), v (towards the viewer)
and r, the reflection of l about n (:func:`reflect`). The extensions, in the
lecture's order: emissive light ``k_e``, light-source attenuation ``f_att``
on the diffuse *and* specular terms (:func:`attenuation`), and coloured
lights, where every intensity and coefficient is an RGB triple and the
equation holds per channel. :func:`phong_intensity` is the equation;
:class:`Light`, :class:`Material` and :func:`shade` apply it to many points
and several lights. All of them, and :func:`graphics.render.render` through
:func:`shade_rows` and :func:`light_rows` (the same without the argument
checks, for a caller that lights in batches), share one lighting kernel,
:func:`lambert_and_highlight`.

As the errata say, a light behind the surface gives nothing: the model uses
``max(0, l·n)`` and ``max(0, v·r)``, and no specular term where ``l·n <= 0``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from graphics._checks import (
    check_array,
    check_nonzero,
    check_range,
    check_scalar,
    check_vector,
    normalize,
)
from graphics._geometry import dot_columns, dot_rows

__all__ = [
    "reflect",
    "phong_intensity",
    "attenuation",
    "Light",
    "Material",
    "shade",
    "shade_rows",
    "light_rows",
    "check_lighting",
    "lambert_and_highlight",
]


def _directions(x: ArrayLike, name: str) -> np.ndarray:
    """Unit vectors from one vector (3,) or rows (N, 3)."""
    return normalize(check_array(x, name, [(3,), ("N", 3)]), name)


def reflect(l: ArrayLike, n: ArrayLike) -> np.ndarray:  # noqa: E741 - the lecture's name
    """Reflect ``l`` about the normal ``n``: ``r = 2 (n·l) n - l``.

    ``n`` is normalized first (the formula needs a unit normal); ``l`` is
    not, so ``r`` has the length of ``l`` and, for unit ``l``, is unit too.

    Parameters
    ----------
    l : array_like, shape (3,) or (N, 3)
        Vectors pointing away from the surface (towards the light).
    n : array_like, shape (3,) or (N, 3)
        Normals, non-zero; broadcast against ``l``.

    Returns
    -------
    numpy.ndarray, shape (3,) or (N, 3)
        The reflected vectors.

    Raises
    ------
    ValueError
        If a shape is wrong, the row counts differ, or a normal is zero.

    Examples
    --------
    >>> reflect([1.0, 1.0, 0.0], [0.0, 2.0, 0.0])
    array([-1.,  1.,  0.])
    """
    l = check_array(l, "l", [(3,), ("N", 3)])  # noqa: E741
    n = _directions(n, "n")
    _check_rows(("l", l), ("n", n))
    return 2.0 * dot_rows(n, l)[..., None] * n - l


def _check_rows(*named: tuple[str, np.ndarray]) -> None:
    """Arrays of shape (3,) or (N, 3) broadcast only if every N is the same."""
    counts = {name: a.shape[0] for name, a in named if a.ndim == 2}
    if len(set(counts.values())) > 1:
        listed = ", ".join(f"{name} has {count}" for name, count in counts.items())
        raise ValueError(f"{', '.join(counts)} must have the same number of rows; {listed}")


def _rows(x: np.ndarray) -> np.ndarray:
    """One vector (3,) as it is, rows (N, 3) as component rows (3, N)."""
    return x if x.ndim == 1 else np.ascontiguousarray(x.T)


def _channels(x: ArrayLike, name: str, high: float = np.inf) -> np.ndarray:
    """An intensity or coefficient: a scalar or an RGB triple, non-negative."""
    return check_range(check_array(x, name, [(), (3,)]), name, 0.0, high)


def phong_intensity(
    n: ArrayLike,
    l: ArrayLike,  # noqa: E741 - the lecture's name
    v: ArrayLike,
    ia: ArrayLike,
    id: ArrayLike,
    is_: ArrayLike,
    ka: ArrayLike,
    kd: ArrayLike,
    ks: ArrayLike,
    shininess: float,
    ke: ArrayLike = 0.0,
    f_att: ArrayLike = 1.0,
) -> np.ndarray:
    """The Phong illumination equation with emission and attenuation.

    ``I = ke + ia·ka + f_att·(id·kd·max(0, l·n) + is_·ks·max(0, v·r)^shininess)``
    with ``r = reflect(l, n)`` and the specular term 0 where ``l·n <= 0``.
    ``n``, ``l`` and ``v`` are normalized inside, so any non-zero lengths do.

    Parameters
    ----------
    n, l, v : array_like, shape (3,) or (N, 3)
        Normal, direction towards the light, direction towards the viewer; one
        vector or one per point (the row counts must agree).
    ia, id, is_ : float or array_like, shape (3,)
        Ambient, diffuse and specular light intensities, non-negative; a
        triple is an RGB light.
    ka, kd, ks : float or array_like, shape (3,)
        Ambient, diffuse and specular material coefficients in [0, 1].
    shininess : float
        The specular exponent f, at least 0 (larger means a smaller highlight).
    ke : float or array_like, shape (3,), optional
        Emissive coefficient in [0, 1]: light of the material's own.
    f_att : float or array_like, shape (N,), optional
        Attenuation factor in [0, 1] (see :func:`attenuation`); one, or one
        per point.

    Returns
    -------
    numpy.ndarray
        The intensity, shape ``P + C``: ``P`` is ``()`` for single vectors or
        ``(N,)`` for rows, ``C`` is ``()`` when every intensity and
        coefficient is a scalar or ``(3,)`` when any is RGB. Single vectors
        and scalars give a 0-d array.

    Raises
    ------
    ValueError
        If a vector is zero or has the wrong shape, the row counts differ, or a
        coefficient, intensity, ``shininess`` or ``f_att`` is out of range.

    Examples
    --------
    Light straight above a surface facing up, seen from the mirror direction:

    >>> up = [0.0, 0.0, 1.0]
    >>> phong_intensity(up, up, up, 1.0, 1.0, 1.0, 0.1, 0.6, 0.3, 10.0)
    array(1.)

    A red light on a grey material, viewed from the side (no highlight):

    >>> phong_intensity(up, up, [1.0, 0.0, 0.0], [0.2, 0.0, 0.0], [1.0, 0.0, 0.0],
    ...                 1.0, 0.5, 0.5, 0.5, 100.0)
    array([0.6, 0. , 0. ])
    """
    n, l, v = _directions(n, "n"), _directions(l, "l"), _directions(v, "v")  # noqa: E741
    _check_rows(("n", n), ("l", l), ("v", v))
    terms = {
        name: _channels(x, name, high)
        for name, x, high in [
            ("ia", ia, np.inf),
            ("id", id, np.inf),
            ("is_", is_, np.inf),
            ("ka", ka, 1.0),
            ("kd", kd, 1.0),
            ("ks", ks, 1.0),
            ("ke", ke, 1.0),
        ]
    }
    shininess = check_scalar(shininess, "shininess", low=0.0)
    if n.ndim == l.ndim == v.ndim == 1:
        diffuse, specular = lambert_and_highlight(n, l, v, shininess)
    else:
        # Single vectors become one column that broadcasts against the rows.
        columns = [_rows(x) if x.ndim == 2 else x[:, None] for x in (n, l, v)]
        diffuse, specular = lambert_and_highlight(*columns, shininess)
    rows = np.broadcast_shapes(n.shape[:-1], l.shape[:-1])  # the points that f_att may list
    f_att = check_range(check_array(f_att, "f_att", [(), rows]), "f_att", 0.0, 1.0)
    if any(t.ndim for t in terms.values()):
        diffuse, specular, f_att = diffuse[..., None], specular[..., None], f_att[..., None]
    lit = terms["id"] * terms["kd"] * diffuse + terms["is_"] * terms["ks"] * specular
    return np.asarray(terms["ke"] + terms["ia"] * terms["ka"] + f_att * lit, dtype=np.float64)


def attenuation(
    distance: ArrayLike, constant: float = 0.0, linear: float = 0.0, quadratic: float = 1.0
) -> np.ndarray:
    """Light-source attenuation ``min(1, 1 / (c + l·d + q·d²))``.

    The defaults give the lecture's ``1 / d²``; the ``min`` keeps a light
    close to the surface from brightening it without bound.

    Parameters
    ----------
    distance : float or array_like
        Distances to the light, non-negative, any shape.
    constant, linear, quadratic : float, optional
        The coefficients c, l, q: non-negative and not all zero.

    Returns
    -------
    numpy.ndarray
        Factors in (0, 1], same shape as ``distance`` (0-d for a number).

    Raises
    ------
    ValueError
        If a distance or coefficient is negative or every coefficient is 0.

    Examples
    --------
    >>> attenuation([0.5, 1.0, 2.0, 4.0])
    array([1.    , 1.    , 0.25  , 0.0625])
    >>> attenuation(3.0, constant=1.0, linear=1.0, quadratic=0.0)
    array(0.25)
    """
    c = check_scalar(constant, "constant", low=0.0)
    lin = check_scalar(linear, "linear", low=0.0)
    q = check_scalar(quadratic, "quadratic", low=0.0)
    if c == lin == q == 0.0:
        raise ValueError("constant, linear and quadratic must not all be 0; got 0, 0, 0")
    d = check_range(check_array(distance, "distance"), "distance", 0.0, np.inf)
    return np.asarray(_attenuation(d, c, lin, q), dtype=np.float64)


def _attenuation(d: np.ndarray, c: float, lin: float, q: float) -> np.ndarray:
    """:func:`attenuation` of checked distances and coefficients."""
    # min(1, 1/x) is 1 wherever x <= 1, which also covers x = 0 without dividing.
    return 1.0 / np.maximum(c + (lin + q * d) * d, 1.0)


def _frozen(x: np.ndarray) -> np.ndarray:
    x.flags.writeable = False
    return x


def _rgb(x: ArrayLike, name: str, high: float = np.inf) -> np.ndarray:
    """A scalar or an RGB triple stored as a read-only array of shape (3,)."""
    return _frozen(np.broadcast_to(_channels(x, name, high), (3,)).copy())


@dataclass(frozen=True, eq=False)
class Light:
    """A point light with ambient, diffuse and specular intensities.

    Each intensity is a non-negative scalar or an RGB triple (a coloured
    light) and is stored as a read-only float64 array of shape (3,).
    ``attenuation`` holds the (constant, linear, quadratic) coefficients of
    :func:`attenuation`; the default (1, 0, 0) means no attenuation (use
    (0, 0, 1) for the lecture's ``1 / d²``). Lights compare by identity.

    Parameters
    ----------
    position : array_like, shape (3,)
        Where the light is, in world space.
    ambient, diffuse, specular : float or array_like, shape (3,), optional
        The intensities I_a, I_d, I_s.
    attenuation : array_like, shape (3,), optional
        (constant, linear, quadratic), non-negative, not all zero.

    Raises
    ------
    ValueError
        If a value has the wrong shape or is out of range.

    Examples
    --------
    >>> light = Light([0.0, 5.0, 0.0], diffuse=[1.0, 0.5, 0.5])
    >>> light.diffuse
    array([1. , 0.5, 0.5])
    >>> light.ambient
    array([0.1, 0.1, 0.1])
    """

    position: ArrayLike
    ambient: ArrayLike = 0.1
    diffuse: ArrayLike = 1.0
    specular: ArrayLike = 1.0
    attenuation: ArrayLike = (1.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "position", _frozen(check_vector(self.position, "position", 3).copy()))
        for name in ("ambient", "diffuse", "specular"):
            set_(self, name, _rgb(getattr(self, name), name))
        coefficients = _rgb(check_vector(self.attenuation, "attenuation", 3), "attenuation")
        if not np.any(coefficients):
            raise ValueError("attenuation must not be all zero; got (0, 0, 0)")
        set_(self, "attenuation", coefficients)


@dataclass(frozen=True, eq=False)
class Material:
    """How a surface reflects light: the Phong coefficients and emission.

    Each coefficient is a scalar or an RGB triple in [0, 1], stored as a
    read-only float64 array of shape (3,). Materials compare by identity.

    Parameters
    ----------
    ka, kd, ks : float or array_like, shape (3,), optional
        Ambient, diffuse and specular coefficients.
    shininess : float, optional
        The specular exponent, at least 0.
    ke : float or array_like, shape (3,), optional
        Emissive coefficient.

    Raises
    ------
    ValueError
        If a value has the wrong shape or is out of range.

    Examples
    --------
    >>> Material(kd=[0.8, 0.1, 0.1]).kd
    array([0.8, 0.1, 0.1])
    >>> Material().shininess
    32.0
    """

    ka: ArrayLike = 0.2
    kd: ArrayLike = 0.7
    ks: ArrayLike = 0.5
    shininess: float = 32.0
    ke: ArrayLike = 0.0

    def __post_init__(self) -> None:
        for name in ("ka", "kd", "ks", "ke"):
            object.__setattr__(self, name, _rgb(getattr(self, name), name, 1.0))
        object.__setattr__(self, "shininess", check_scalar(self.shininess, "shininess", low=0.0))


def shade(
    points: ArrayLike,
    normals: ArrayLike,
    eye: ArrayLike,
    lights: Light | Sequence[Light],
    material: Material,
) -> np.ndarray:
    """Colour surface points by the Phong model, summed over several coloured lights.

    For each point: ``ke`` plus, for every light, ``ia·ka`` and the attenuated
    diffuse and specular terms of :func:`phong_intensity`, with ``l`` towards
    the light's position, ``v`` towards the eye and the attenuation from the
    point's distance to the light. The sum is clipped to [0, 1].

    Parameters
    ----------
    points : array_like, shape (N, 3)
        Surface points, world space.
    normals : array_like, shape (N, 3)
        Their normals (normalized inside; non-zero).
    eye : array_like, shape (3,)
        The viewer's position.
    lights : Light or sequence of Light
        The lights; an empty sequence leaves only the emission.
    material : Material
        The surface's material.

    Returns
    -------
    numpy.ndarray, shape (N, 3)
        RGB colours in [0, 1].

    Raises
    ------
    ValueError
        If a shape is wrong, a normal is zero, a point lies on the eye or on a
        light, or ``lights`` / ``material`` are of the wrong kind.

    Examples
    --------
    A white light straight above a red plastic point, seen from above:

    >>> points, normals = [[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]]
    >>> light = Light([0.0, 0.0, 2.0], ambient=0.0)
    >>> material = Material(ka=0.0, kd=[0.5, 0.0, 0.0], ks=0.25)
    >>> shade(points, normals, [0.0, 0.0, 5.0], light, material)
    array([[0.75, 0.25, 0.25]])
    """
    points = check_array(points, "points", ("N", 3))
    normals = check_array(normals, "normals", (points.shape[0], 3))
    rgb = shade_rows(_rows(points), _rows(normals), eye, lights, material)
    return np.ascontiguousarray(rgb.T)


def check_lighting(lights: Light | Sequence[Light], material: Material) -> list[Light]:
    """Check the ``lights`` and ``material`` arguments of :func:`shade`; the lights as a list.

    What :func:`shade` and :func:`graphics.render.render` check first, so a
    caller that lights many batches can check once.

    Raises
    ------
    ValueError
        If ``lights`` is not a :class:`Light` or a sequence of them (a ``str``
        is not), or ``material`` is not a :class:`Material`.

    Examples
    --------
    >>> len(check_lighting(Light([0, 0, 1]), Material()))
    1
    >>> check_lighting("lamp", Material())
    Traceback (most recent call last):
        ...
    ValueError: lights must be a Light or a sequence of Lights; got str
    """
    if isinstance(lights, Light):
        lights = [lights]
    # A str is a Sequence too, of one-letter strs: say what came, not its first letter.
    if isinstance(lights, str | bytes) or not isinstance(lights, Sequence):
        raise ValueError(
            f"lights must be a Light or a sequence of Lights; got {type(lights).__name__}"
        )
    lights = list(lights)
    for i, light in enumerate(lights):
        if not isinstance(light, Light):
            raise ValueError(f"lights must be Light objects; got {type(light).__name__} at {i}")
    if not isinstance(material, Material):
        raise ValueError(f"material must be a Material; got {type(material).__name__}")
    return lights


# --- The lighting kernel, on component rows ----------------------------------------
#
# One kernel does the lighting of phong_intensity, shade and graphics.render:
# lambert_and_highlight below. Vectors are component rows, shape (3, N) (see
# graphics._geometry): each of x, y and z is one contiguous array, which
# numpy runs through far faster than the stride-3 columns of an (N, 3) array.

_TINY = np.finfo(np.float64).tiny


def lambert_and_highlight(
    n: np.ndarray,
    l: np.ndarray,  # noqa: E741 - the lecture's name
    v: np.ndarray,
    shininess: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The two factors of the Phong model: ``max(0, l·n)`` and ``max(0, v·r)^f``.

    With ``r = 2 (n·l) n - l`` (:func:`reflect`), and the highlight 0 where
    ``l·n <= 0`` (a light behind the surface gives nothing). The vectors are
    unit vectors as component rows: ``n[0]`` holds the x of every normal.
    This is the lighting kernel :func:`phong_intensity`, :func:`shade` and
    :func:`graphics.render.render` share; nothing is checked here.

    Parameters
    ----------
    n, l, v : numpy.ndarray, shape (3, N) or (3,)
        Unit normals, unit directions towards the light and towards the
        viewer; broadcast against each other.
    shininess : float
        The specular exponent, at least 0.

    Returns
    -------
    diffuse, specular : numpy.ndarray, shape (N,) or ()
        ``max(0, l·n)`` and the highlight factor.

    Examples
    --------
    Light from 60 degrees, seen from the mirror direction:

    >>> s = np.sqrt(3) / 2
    >>> n, l, v = np.array([0.0, 0, 1]), np.array([s, 0, 0.5]), np.array([-s, 0, 0.5])
    >>> diffuse, specular = lambert_and_highlight(n, l, v, 8.0)
    >>> float(diffuse), float(specular)
    (0.5, 1.0)
    """
    ln = dot_columns(l, n)
    r = (2.0 * ln) * n
    r -= l
    vr = np.maximum(dot_columns(v, r), 0.0)
    # 0^0 = 1: with f = 0 the highlight is 1 where lit. (vr is used up.)
    specular = _power(vr, shininess)
    specular *= ln > 0.0
    return np.maximum(ln, 0.0), specular


def _power(x: np.ndarray, exponent: float) -> np.ndarray:
    """``x ** exponent`` for ``x >= 0``; a whole exponent by repeated squaring.

    The power is the costliest operation of the model: the usual whole
    shininess (8, 32, 100) takes a few multiplications instead of ``pow``
    (32 is five squarings). ``x``, a float64 array, is used up (squared in place).
    """
    if not float(exponent).is_integer() or exponent > 2**16:
        return np.power(x, exponent)
    e = int(exponent)
    if e == 0:
        return np.ones(np.shape(x))
    square = x  # x^1, x^2, x^4, ...: one per bit of e
    while not e & 1:
        square *= square
        e >>= 1
    result = square.copy() if e > 1 else square  # the lowest bit of e
    while e > 1:
        e >>= 1
        square *= square
        if e & 1:
            result *= square
    return result


def _unit(v: np.ndarray, name: str) -> np.ndarray:
    """The columns of ``v``, shape (3, N), scaled to unit length; a zero one raises.

    The message of :func:`graphics._checks.normalize` on ``v.T``.
    """
    length = np.sqrt(dot_columns(v, v))
    if not _all_above_tiny(length):
        normalize(v.T, name)  # raises, naming the first zero vector
    return v / length


def _all_above_tiny(length: np.ndarray) -> bool:
    """Whether every length is over ``_TINY`` (and none is NaN), in one pass."""
    return not len(length) or bool(length.min() > _TINY)


def shade_rows(
    points: ArrayLike,
    normals: ArrayLike,
    eye: ArrayLike,
    lights: Light | Sequence[Light],
    material: Material,
) -> np.ndarray:
    """:func:`shade` on component rows: points and normals (3, N) in, RGB (3, N) out.

    The layout :mod:`graphics.render` keeps its fragments in; the same
    checks, the same kernel and the same values as :func:`shade`.

    Parameters
    ----------
    points : array_like, shape (3, N)
        Surface points, world space, as component rows.
    normals : array_like, shape (3, N)
        Their normals (normalized inside; non-zero), as component rows.
    eye : array_like, shape (3,)
        The viewer's position.
    lights : Light or sequence of Light
        The lights.
    material : Material
        The surface's material.

    Returns
    -------
    numpy.ndarray, shape (3, N)
        RGB colours in [0, 1], row 0 red.

    Raises
    ------
    ValueError
        As :func:`shade`.

    Examples
    --------
    >>> light = Light([0.0, 0.0, 2.0], ambient=0.0)
    >>> material = Material(ka=0.0, kd=[0.5, 0.0, 0.0], ks=0.25)
    >>> shade_rows([[0.0], [0.0], [0.0]], [[0.0], [0.0], [1.0]], [0.0, 0.0, 5.0], light, material)
    array([[0.75],
           [0.25],
           [0.25]])
    """
    points = check_array(points, "points", (3, "N"))
    normals = check_array(normals, "normals", (3, points.shape[1]))
    eye = check_vector(eye, "eye", 3)
    return light_rows(points, normals, eye, check_lighting(lights, material), material)


def light_rows(
    points: np.ndarray,
    normals: np.ndarray,
    eye: np.ndarray,
    lights: list[Light],
    material: Material,
) -> np.ndarray:
    """:func:`shade_rows` on arguments its caller has checked: the lighting alone.

    For a caller that lights one scene in many batches, as
    :func:`graphics.render.render` lights its fragments a few thousand at a
    time: ``points`` and ``normals`` are finite float64 arrays (3, N),
    ``eye`` a float64 array (3,), ``lights`` the list
    :func:`check_lighting` returns. What depends on the geometry is still
    checked: a zero normal, or a point on the eye or on a light, raises as
    in :func:`shade`.

    Examples
    --------
    >>> light = Light([0.0, 0.0, 2.0], ambient=0.0)
    >>> material = Material(ka=0.0, kd=[0.5, 0.0, 0.0], ks=0.25)
    >>> up = np.array([[0.0], [0.0], [1.0]])
    >>> light_rows(np.zeros((3, 1)), up, np.array([0.0, 0.0, 5.0]), [light], material)
    array([[0.75],
           [0.25],
           [0.25]])
    """
    unit = _unit(normals, "normals")
    out = np.empty(points.shape)
    # Chunks small enough for the temporaries to stay in cache: each term is
    # a cheap pass over the points, so memory traffic sets the time.
    for start in range(0, points.shape[1], _CHUNK):
        rows = slice(start, start + _CHUNK)
        chunk = points[:, rows], unit[:, rows], eye, lights, material, out[:, rows]
        if not _shade_chunk(*chunk):
            # Raises shade()'s message, with the index among all the points;
            # it finds the same zero lengths, so the line after is a safeguard.
            _check_distances(points, eye, lights)
            _shade_chunk(*chunk, checked=False)
    return out


_CHUNK = 2**13


def _check_distances(points: np.ndarray, eye: np.ndarray, lights: list[Light]) -> None:
    """Raise if a point, (3, N), lies on the eye or on a light, in :func:`shade`'s order."""
    check_nonzero((eye[:, None] - points).T, "eye - points")
    for light in lights:
        check_nonzero((light.position[:, None] - points).T, "light.position - points")


def _shade_chunk(
    points: np.ndarray,
    normals: np.ndarray,
    eye: np.ndarray,
    lights: list[Light],
    material: Material,
    out: np.ndarray,
    checked: bool = True,
) -> bool:
    """Light one chunk into ``out``; ``False`` (``out`` unfinished) if a distance is 0.

    With ``checked=False`` zero distances are not looked for.
    """
    view = eye[:, None] - points
    length = np.sqrt(dot_columns(view, view))
    if checked and not _all_above_tiny(length):
        return False
    view /= length
    # The emission and every light's ambient term are the same at all points.
    ambient = material.ke + sum(light.ambient * material.ka for light in lights)
    # A white light on a grey surface (as by default) lights every channel the
    # same: then one channel is lit, and copied to the other two at the end.
    grey = _is_grey(ambient) and all(
        _is_grey(light.diffuse * material.kd) and _is_grey(light.specular * material.ks)
        for light in lights
    )
    lit = out[:1] if grey else out
    lit[:] = ambient[: len(lit), None]
    for light in lights:
        to_light = light.position[:, None] - points
        distance = np.sqrt(dot_columns(to_light, to_light))
        if checked and not _all_above_tiny(distance):
            return False
        to_light /= distance
        diffuse, specular = lambert_and_highlight(normals, to_light, view, material.shininess)
        kd, ks = light.diffuse * material.kd, light.specular * material.ks
        c, linear, quadratic = light.attenuation
        if linear or quadratic:
            factor = _attenuation(distance, c, linear, quadratic)
            diffuse *= factor
            specular *= factor
        elif c > 1.0:
            # No distance terms: the factor min(1, 1/c) is the same for every
            # point, and 1 (nothing to do) for c <= 1, as by default.
            kd, ks = kd / c, ks / c
        if _is_grey(kd) and _is_grey(ks):  # this light is the same in every channel
            term = kd[0] * diffuse
            term += ks[0] * specular
            lit += term
        else:
            for channel in range(3):
                out[channel] += kd[channel] * diffuse
                out[channel] += ks[channel] * specular
    np.minimum(lit, 1.0, out=lit)  # every term is at least 0: only 1 can be passed
    if grey:
        out[1:] = lit
    return True


def _is_grey(rgb: np.ndarray) -> bool:
    """Whether an RGB triple (3,) has the same value in every channel."""
    return bool(rgb[0] == rgb[1] == rgb[2])
