"""Contact laws: force-penetration loading curves, their series combination, and the layered power laws
that Exudyn's pair contacts evaluate.

A loading curve is a table of penetration (m) and force (N), linear from the origin to its first point
and extended with its last slope beyond its last point (as a crash code interpolates it). Exudyn's
``ObjectContactSphereTriangle`` and ``ObjectContactSphereSphere`` evaluate ``k * delta**n`` per pair, so
a curve becomes a sum of *layers* ``k_i * max(0, delta - onset_i)**n_i``: one pair object per layer, the
layer's sphere smaller by its onset. A curve that one power law follows within
:data:`SINGLE_LAYER_TOLERANCE` gets one layer (the head's curve is cubic to the printed digits);
otherwise non-negative linear layers start at the curve's own points, which reproduces a stiffening
(convex) piecewise-linear curve exactly and fits a softening one in the least-squares sense.

Dissipation is the pair's restitution model (Exudyn ``impactModel = 2``, the Gonthier et al. (2004) /
Flores et al. (2011) mixed model: a Hunt-Crossley-type damping ``lambda * k * delta**n * d(delta)/dt`` with
``lambda`` set from the coefficient of restitution and the impact speed), so the force is zero at first
touch and at separation, loading follows the curve when slow, and an impact rebounds with the stated
coefficient (tests).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from functools import lru_cache
from typing import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hbexu.errors import HbexuInputError

#: one power law is used when it meets every curve point within this relative force error
SINGLE_LAYER_TOLERANCE = 0.10
#: at most this many linear layers (pair objects) per contact
MAX_LAYERS = 3
EXPONENT_RANGE = (1.0, 6.0)
#: fit errors are relative to a point's force but at least this fraction of the curve's largest force
ERROR_FLOOR = 0.02


@dataclass(frozen=True, eq=False)  # compared and hashed by identity: curves are made once and cached
class LoadingCurve:
    """A force-penetration loading curve.

    Attributes
    ----------
    name : str
        What it describes (a body region, a vehicle zone, or a combination ``"a + b"``).
    penetration_m : (n,) float
        Strictly increasing penetrations, m (> 0).
    force_N : (n,) float
        Strictly increasing forces at those penetrations, N (> 0).
    """

    name: str
    penetration_m: NDArray[np.float64]
    force_N: NDArray[np.float64]

    def __post_init__(self) -> None:
        for label in ("penetration_m", "force_N"):
            values = np.array(getattr(self, label), dtype=float).reshape(-1)
            if len(values) < 1 or not np.all(np.isfinite(values)) or np.any(values <= 0):
                raise HbexuInputError(f"loading curve {self.name!r}: {label} must be finite and > 0, "
                                      f"got {values.tolist()}")
            if np.any(np.diff(values) <= 0):
                raise HbexuInputError(f"loading curve {self.name!r}: {label} must increase strictly, "
                                      f"got {values.tolist()}")
            values.setflags(write=False)
            object.__setattr__(self, label, values)
        if len(self.penetration_m) != len(self.force_N):
            raise HbexuInputError(f"loading curve {self.name!r}: {len(self.penetration_m)} penetrations "
                                  f"but {len(self.force_N)} forces")

    def scaled(self, factor: float) -> "LoadingCurve":
        """The same curve with every force multiplied by ``factor`` (a stiffer or softer specimen)."""
        return LoadingCurve(f"{self.name} x {factor:g}", self.penetration_m, self.force_N * factor)

    def _nodes(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return np.concatenate([[0.0], self.penetration_m]), np.concatenate([[0.0], self.force_N])

    def force_at(self, penetration_m: ArrayLike) -> NDArray[np.float64]:
        """Force at a penetration (0 for none), N."""
        delta, force = self._nodes()
        x = np.maximum(np.asarray(penetration_m, dtype=float), 0.0)
        slope = (force[-1] - force[-2]) / (delta[-1] - delta[-2])
        return np.where(x <= delta[-1], np.interp(x, delta, force), force[-1] + slope * (x - delta[-1]))

    def penetration_at(self, force_N: ArrayLike) -> NDArray[np.float64]:
        """Penetration at a force (the inverse of :meth:`force_at`), m."""
        delta, force = self._nodes()
        f = np.maximum(np.asarray(force_N, dtype=float), 0.0)
        slope = (force[-1] - force[-2]) / (delta[-1] - delta[-2])
        return np.where(f <= force[-1], np.interp(f, force, delta), delta[-1] + (f - force[-1]) / slope)

    def secant_stiffness_N_per_m(self, force_N: float) -> float:
        """Force over penetration at ``force_N``, N/m."""
        if not force_N > 0:
            raise HbexuInputError(f"reference force must be > 0 N, got {force_N}")
        return float(force_N / self.penetration_at(force_N))


@lru_cache(maxsize=256)
def linear_curve(name: str, stiffness_N_per_m: float, force_N: float = 1.0e5) -> LoadingCurve:
    """A linear curve (a structure given by one stiffness) up to ``force_N`` and beyond."""
    if not (np.isfinite(stiffness_N_per_m) and stiffness_N_per_m > 0):
        raise HbexuInputError(f"{name}: stiffness must be > 0 N/m, got {stiffness_N_per_m}")
    return LoadingCurve(name, np.array([force_N / stiffness_N_per_m]), np.array([force_N]))


def in_series(curves: Sequence[LoadingCurve]) -> LoadingCurve:
    """Two or more deformable sides in contact: at each force the penetrations add.

    The result is tabulated at every force point of every side (and their combined range).
    """
    if not curves:
        raise HbexuInputError("in_series needs at least one curve")
    if len(curves) == 1:
        return curves[0]
    forces = np.unique(np.concatenate([c.force_N for c in curves]))
    forces = forces[forces <= min(c.force_N[-1] for c in curves if len(c.force_N) > 1) * 1.0000001] \
        if any(len(c.force_N) > 1 for c in curves) else forces
    penetration = sum(c.penetration_at(forces) for c in curves)
    return LoadingCurve(" + ".join(c.name for c in curves), penetration, forces)


@dataclass(frozen=True)
class Layer:
    """One power-law layer ``stiffness * max(0, delta - onset_m)**exponent`` (N; delta in m)."""

    onset_m: float
    stiffness: float
    exponent: float


@dataclass(frozen=True)
class ContactLaw:
    """The contact law of one pairing of surfaces, as Exudyn pair objects evaluate it.

    Attributes
    ----------
    curve : LoadingCurve
        The loading curve it follows (the sides in series).
    layers : tuple of Layer
        Its representation: one pair object per layer.
    restitution : float
        Coefficient of restitution of the pair's impact model, (0, 1].
    friction : float
        Coulomb friction coefficient (regularised), >= 0.
    fit_error : float
        Largest relative force error of the layers at the curve's points.
    """

    curve: LoadingCurve
    layers: tuple[Layer, ...]
    restitution: float
    friction: float
    fit_error: float

    def force_N(self, penetration_m: ArrayLike) -> NDArray[np.float64]:
        """Quasi-static (elastic) force of the layers at a penetration, N."""
        x = np.asarray(penetration_m, dtype=float)
        return sum(layer.stiffness * np.maximum(x - layer.onset_m, 0.0) ** layer.exponent for layer in self.layers)

    def tangent_stiffness_N_per_m(self, penetration_m: float) -> float:
        """d(force)/d(penetration) of the layers, N/m."""
        return float(sum(layer.stiffness * layer.exponent * max(penetration_m - layer.onset_m, 0.0)
                         ** (layer.exponent - 1.0) for layer in self.layers))


def _power_fit(delta: NDArray[np.float64], force: NDArray[np.float64]) -> Layer:
    # weighted towards the high forces, where contacts do their work
    exponent, _ = np.polyfit(np.log(delta), np.log(force), 1, w=np.sqrt(force / force[-1]))
    exponent = float(np.clip(exponent, *EXPONENT_RANGE))
    weights = force / force[-1]
    stiffness = float(np.exp(np.average(np.log(force) - exponent * np.log(delta), weights=weights)))
    return Layer(0.0, stiffness, exponent)


def _relative_error(layers: Sequence[Layer], curve: LoadingCurve) -> float:
    """Largest force error at the curve points relative to the point's force, but at least
    :data:`ERROR_FLOOR` of the largest force (a 15 N error at 15 N does not matter in a 30 kN strike)."""
    fitted = sum(layer.stiffness * np.maximum(curve.penetration_m - layer.onset_m, 0.0) ** layer.exponent
                 for layer in layers)
    scale = np.maximum(curve.force_N, ERROR_FLOOR * curve.force_N[-1])
    return float(np.max(np.abs(fitted - curve.force_N) / scale))


def _fit_samples(curve: LoadingCurve) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Where :func:`_linear_layers` compares layers with the curve: penetrations, the curve's forces there
    and the error scale of each (its force, at least :data:`ERROR_FLOOR` of the largest)."""
    samples = np.linspace(curve.penetration_m[0] * 0.1, curve.penetration_m[-1], 200)
    target = curve.force_at(samples)
    return samples, target, np.maximum(target, ERROR_FLOOR * curve.force_N[-1])


def _linear_layers(samples: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]],
                   onsets: NDArray[np.float64]) -> tuple[Layer, ...]:
    """Non-negative linear layers at ``onsets`` fitted to a curve's :func:`_fit_samples` in relative (not
    absolute) error."""
    from scipy.optimize import nnls

    penetration, target, scale = samples
    basis = np.maximum(penetration[:, None] - onsets[None, :], 0.0)
    stiffness, _ = nnls(basis / scale[:, None], target / scale)
    return tuple(Layer(float(o), float(k), 1.0) for o, k in zip(onsets, stiffness) if k > 0)


def fit_layers(curve: LoadingCurve, max_layers: int = MAX_LAYERS) -> tuple[tuple[Layer, ...], float]:
    """Layers that follow ``curve`` and their largest relative force error at its points.

    One power law when it meets :data:`SINGLE_LAYER_TOLERANCE`; otherwise linear layers starting at the
    origin and at up to ``max_layers - 1`` of the curve's points (the best choice of points), whichever
    follows the curve better.
    """
    from itertools import combinations

    if len(curve.force_N) == 1:
        return (Layer(0.0, float(curve.force_N[0] / curve.penetration_m[0]), 1.0),), 0.0
    best: tuple[tuple[Layer, ...], float] = ((_power_fit(curve.penetration_m, curve.force_N),), np.inf)
    best = (best[0], _relative_error(best[0], curve))
    if best[1] <= SINGLE_LAYER_TOLERANCE or max_layers == 1:
        return best
    candidates, samples = curve.penetration_m[:-1], _fit_samples(curve)
    for count in range(1, min(max_layers - 1, len(candidates)) + 1):
        for chosen in combinations(candidates, count):
            layers = _linear_layers(samples, np.array((0.0,) + chosen))
            for option in (layers, _steepened(curve, layers)):
                error = _relative_error(option, curve)
                if error < best[1] - 1e-12:
                    best = (option, error)
    return best


def _steepened(curve: LoadingCurve, layers: tuple[Layer, ...]) -> tuple[Layer, ...]:
    """The layers with the deepest one refitted as a power law of what the others leave of the curve (a
    curve that keeps stiffening beyond its last break)."""
    if len(layers) < 2:
        return layers
    last, others = layers[-1], layers[:-1]
    deeper = curve.penetration_m > last.onset_m + 1e-9
    rest = curve.force_N[deeper] - sum(layer.stiffness * (curve.penetration_m[deeper] - layer.onset_m) ** layer.exponent
                                       for layer in others)
    if deeper.sum() < 2 or np.any(rest <= 0):
        return layers
    fitted = _power_fit(curve.penetration_m[deeper] - last.onset_m, rest)
    return others + (Layer(last.onset_m, fitted.stiffness, fitted.exponent),)


def contact_law(sides: Sequence[LoadingCurve], restitution: float, friction: float,
                max_layers: int = MAX_LAYERS) -> ContactLaw:
    """The law of surfaces in contact: their curves in series, fitted as at most ``max_layers`` layers."""
    if not 0.0 < restitution <= 1.0:
        raise HbexuInputError(f"coefficient of restitution must be in (0, 1], got {restitution}")
    if not (np.isfinite(friction) and friction >= 0.0):
        raise HbexuInputError(f"friction coefficient must be >= 0, got {friction}")
    curve = in_series(sides)
    layers, error = _fit_of_values(curve.penetration_m.tobytes(), curve.force_N.tobytes(), max_layers)
    return ContactLaw(curve, layers, float(restitution), float(friction), error)


#: the kind of the contact-law fits' disk cache entries (:mod:`hbexu.cache`)
FIT_CACHE_KIND = "contact-law-fit"


@lru_cache(maxsize=4096)
def _fit_of_values(penetration_m: bytes, force_N: bytes, max_layers: int) -> tuple[tuple[Layer, ...], float]:
    """:func:`fit_layers` of the curve with these values (float64 bytes): curves of equal values share one fit
    (a left and a right segment, the same sides under another restitution or friction: half the fits). Kept on
    disk too (:mod:`hbexu.cache`): a process whose fits are all stored does not import scipy.optimize (0.3 s)."""
    from hbexu import cache

    inputs = repr((penetration_m.hex(), force_N.hex(), max_layers)) + cache.module_constants(sys.modules[__name__])
    return cache.cached(FIT_CACHE_KIND, inputs, lambda: fit_layers(
        LoadingCurve("", np.frombuffer(penetration_m), np.frombuffer(force_N)), max_layers), _fit_arrays, _fit_from_arrays)


def _fit_arrays(fit: tuple[tuple[Layer, ...], float]) -> dict[str, np.ndarray]:
    layers, error = fit
    return {"layers": np.array([(layer.onset_m, layer.stiffness, layer.exponent) for layer in layers], dtype=float),
            "fit_error": np.array(error, dtype=float)}


def _fit_from_arrays(arrays: Mapping[str, np.ndarray]) -> tuple[tuple[Layer, ...], float]:
    """The fit of :func:`_fit_arrays`; raises ValueError when the arrays do not make one."""
    layers, error = arrays["layers"], arrays["fit_error"]
    if layers.ndim != 2 or layers.shape[1] != 3 or not 1 <= len(layers) <= MAX_LAYERS or error.shape != () \
            or not (np.isfinite(layers).all() and np.isfinite(error) and error >= 0) \
            or not ((layers[:, 0] >= 0).all() and (layers[:, 1] > 0).all() and (layers[:, 2] >= 1).all()):
        raise ValueError("its arrays do not make a contact-law fit (shapes or values)")
    return tuple(Layer(float(o), float(k), float(n)) for o, k, n in layers), float(error)
