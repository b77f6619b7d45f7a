"""Pair contacts in Exudyn, switched on by proximity, on pools of reusable pair objects.

Every sphere-triangle and sphere-sphere pairing that can ever touch is a *pair* (one per layer of its
:class:`~hbexu.contact.laws.ContactLaw`). :meth:`PairContacts.update`, called after the steps, switches on
every pair whose surfaces are closer than a margin and off the others, every ``period_s``. The margin
covers the largest closing speed over that period, the vehicle's for most pairs and the body's own motion for
those with a surface fixed in space (the road) (a pair switched on already penetrating would start
without its impact speed; :attr:`PairContacts.late_activation_m` records the deepest such start, and runs
check it).

A switched-on pair is an Exudyn pair object (``ObjectContactSphereTriangle`` / ``ObjectContactSphereSphere``).
Exudyn visits every object of a system at every step, switched on or not (9-16 ns each), so the pairs do not
get an object each (3 800 for the pedestrian-van case): the pairs of each kind share one *pool* of objects,
far fewer than the pairs (:func:`pool_size`; 20 runs to rest of five vehicles used at most 102 of 317
sphere-triangle and 89 of 206 sphere-sphere objects at once). A pool object sits on the segments of a
*placement*: one segment and one surface body, or two segments. A pair switched on takes a free object of its
placement, or else moves one from the placement with the most free objects (its markers to the pair's
segments, its surface marker to the pair's surface; Exudyn's coordinate lists are rebuilt once after a
switching that moved objects, about 0.5 ms). The object's own marker on the segment is then moved to the
sphere's centre and the pair's radius, triangle and law are set. An object is handed on only after its pair
has moved away (out of contact), so the state its data node keeps (gap, sliding speed, impact speed) reads
"not in contact" for the next pair as that pair's own would: the forces are the same as with an object per
pair. A surface the whole body may lie on (the road) counts an object for each of its pairs in the pool. A
pool that runs short serves its nearest pairs first and counts the others
(:attr:`PairContacts.pool_shortfalls`); a pair served late shows in the late activation.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from hbexu.assembly.state import NodeStates
from hbexu.contact.laws import ContactLaw, Layer
from hbexu.errors import HbexuInputError, HbexuWarning
from hbexu.stability import DAMPING_STEP_PRODUCT, REFERENCE_STEP_S
from hbexu.versions import GAP_PATHS, gap_kernel

_gapkernel = gap_kernel()


def gap_path() -> str:
    """The path the gaps are worked out by in this process now (:data:`GAP_KERNEL` unless :func:`set_gap_path`)."""
    return "numpy" if _gapkernel is None else "compiled"


#: the gap path installed: ``"numpy"`` where the extension was not built (no C compiler). The two paths
#: (:data:`hbexu.versions.GAP_PATHS`) agree to a few units in the last place (tested), which can move a chaotic run
#: to rest at rounding, so result files name the one that computed them
GAP_KERNEL = gap_path()
#: what a run says once per process when the extension is not installed (it is not an error: the same physics)
NUMPY_PATH_WARNING = ("the pair gaps' compiled extension is not installed (no C compiler when hbexu was installed): "
                      "they, the body's energies and the post-processing's rotations are worked out in numpy, the "
                      "same to a few units in the last place but slower (the Python between the step chunks about "
                      "2.6 x as long, the post-processing 1.6 x); reinstall with gcc present (bash "
                      "scripts/setup.sh installs it) for the compiled path")


def set_gap_path(path: str) -> None:
    """Work the gaps out by ``path`` (one of :data:`GAP_PATHS`) from now on in this process: the numpy path for
    a comparison (``hbexu bench impact --gaps numpy``); ``"compiled"`` needs the extension built."""
    global _gapkernel
    if path not in GAP_PATHS:
        raise HbexuInputError(f"gap path must be one of {list(GAP_PATHS)}, got {path!r}")
    if path == "compiled" and GAP_KERNEL != "compiled":
        raise HbexuInputError("gap path 'compiled' needs hbexu/contact/_gapkernel.c built (a C compiler at install "
                              "time: bash scripts/setup.sh installs gcc); this installation has only 'numpy'")
    _gapkernel = gap_kernel() if path == "compiled" else None

#: The restitution model's damping coefficient is |f(e)| F / v_impact (F the elastic force, f(e) the model's
#: factor, v_impact the speed the pair was struck at, Exudyn's impact model 2). Exudyn damps impacts slower
#: than a pair's ``minimumImpactVelocity`` as if they came at that speed. hbexu sets it to the event's
#: *reference impact speed* (the vehicle's speed; see ``PairContacts``): every pair then has a fixed damping
#: factor, as in Hunt and Crossley's model (K. H. Hunt, F. R. E. Crossley, "Coefficient of restitution
#: interpreted as damping in vibroimpact", J. Appl. Mech. 42 (1975) 440-445), so that a sphere sliding from
#: one triangle onto the next, or a deeper layer starting, does not restart the impact; the stated
#: restitution holds for impacts at the reference speed, and slower ones rebound more. An explicit step h
#: stays stable while c h / m < 2 for the segment mass m: the minimum speed is also at least what keeps
#: c h / m <= DAMPING_STEP_PRODUCT at the largest force of the pair's curve and the reference step
#: (:mod:`hbexu.stability`).
MINIMUM_IMPACT_SPEED_M_S = 0.5


def restitution_factor(restitution: float) -> float:
    """|f(e)| of Exudyn's impact model 2 (Gonthier et al. / Flores et al. mixed): damping = f k delta^n / v."""
    e = restitution
    return 1.5 * (1.0 - e) * (11.0 - e) / (1.0 + 9.0 * e) if e > 1.0 / 3.0 else (1.0 - e * e) / e


def design_frequency_rad_s(law: ContactLaw, mass_kg: float) -> float:
    """The contact's natural frequency at the deepest point of its curve with the segment mass, rad/s
    (how finely a strike on it must be stepped)."""
    return float(np.sqrt(law.tangent_stiffness_N_per_m(float(law.curve.penetration_m[-1])) / mass_kg))


def minimum_impact_speed_m_s(law: ContactLaw, mass_kg: float, reference_speed_m_s: float = MINIMUM_IMPACT_SPEED_M_S
                             ) -> float:
    """The impact speed below which a pair is damped as at this speed (see the notes above)."""
    force = float(law.curve.force_N[-1])
    return max(MINIMUM_IMPACT_SPEED_M_S, reference_speed_m_s,
               restitution_factor(law.restitution) * force * REFERENCE_STEP_S / (DAMPING_STEP_PRODUCT * mass_kg))
#: a layer that starts deeper than this fraction of the sphere (or of both spheres) is left out: the
#: sphere cannot represent such a penetration (counted in ``PairContacts.dropped_layers``)
MAX_ONSET_FRACTION = 0.8
#: pool objects of a kind (see pool_size): at least this many, and this share of the pairs more
POOL_MINIMUM = 32
POOL_SHARE = 0.1
#: a pair that closed faster than the margin allows for is switched on this many periods ahead at that speed
FAST_PAIR_LEAD_PERIODS = 2.0
#: a pair whose gap bound is at least this is apart: its force is zero and is not read (the bound is exact to
#: rounding, 1e-15 m; Exudyn's pairs push only at a negative gap)
TOUCHING_M = 1e-9


def pool_size(pairs: int) -> int:
    """Pair objects of a pool for ``pairs`` pairs (those of full placements not counted): all of them up to
    :data:`POOL_MINIMUM`, then :data:`POOL_SHARE` of the rest more."""
    return min(pairs, POOL_MINIMUM + int(np.ceil(POOL_SHARE * max(pairs - POOL_MINIMUM, 0))))


@dataclass(frozen=True)
class Sphere:
    """A contact sphere as the pair contacts see it.

    Attributes
    ----------
    segment : str
        Segment it belongs to.
    region : str
        Body region of its contact characteristic.
    node : Any
        Exudyn node of the segment (its pose places the sphere).
    marker : Any
        Exudyn rigid-body marker at the sphere centre.
    centre_local_m : (3,) float
        Centre in the segment frame, m.
    radius_m : float
        Radius, m.
    mass_kg : float
        Mass of the segment, kg (bounds the contact damping for a stable explicit step).
    """

    segment: str
    region: str
    node: Any
    marker: Any
    centre_local_m: NDArray[np.float64] = field(repr=False)
    radius_m: float
    mass_kg: float


@dataclass(frozen=True)
class TriangleSurface:
    """Triangles fixed to one body (a vehicle zone, the road).

    Attributes
    ----------
    name : str
        Zone name (``"bumper"``, ``"road"``, ...).
    marker : Any
        Exudyn rigid-body marker at the body's reference point; triangle points are in its frame.
    node : Any or None
        Exudyn node of the body (None: fixed to the ground).
    triangles_m : (n, 3, 3) float
        Triangle corner points in the marker frame, m, counter-clockwise seen from outside.
    include_edges : (n,) int
        Exudyn's edge flags per triangle (1: edge 0-1, 2: edge 1-2, 4: edge 2-0), so that an edge
        shared by two triangles pushes only once.
    """

    name: str
    marker: Any
    node: Any | None
    triangles_m: NDArray[np.float64] = field(repr=False)
    include_edges: NDArray[np.int64] = field(repr=False)


@dataclass(frozen=True)
class _Pair:
    """One pairing as a pool object takes it on: the object's parameters (law, radius, triangle) and where
    the object's markers on the segments sit (one for sphere-triangle, two for sphere-sphere pairs)."""

    name: str
    group: str
    placement: tuple[Any, ...]
    parameters: Mapping[str, Any]
    marker_positions_m: tuple[tuple[float, float, float], ...]


@dataclass
class _Placement:
    """Where a pool object sits to serve some pairs: on one segment and one surface body (sphere-triangle)
    or on two segments (sphere-sphere)."""

    kind: str
    bodies: tuple[Any, ...]
    surface_marker: Any
    #: the pool counts an object for every pair here (pairs that are near all at once: a body lying on the road)
    full: bool = False
    pairs: list[int] = field(default_factory=list)
    #: the free pool objects placed here
    free: list[int] = field(default_factory=list)


class PairContacts:
    """The pair contacts of one system, their pools of Exudyn objects and their proximity switching.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    margin_m : float
        Pairs closer than this (surface to surface) are switched on, m.
    period_s : float
        Time between two switchings, s.
    friction_regularisation_m_s : float
        Sliding speed below which friction grows linearly with the speed (Exudyn's
        ``frictionProportionalZone``), m/s.
    closing_speed_m_s : float
        The fastest two surfaces can approach each other, m/s (for scheduling the switchings).
    initial_data : Mapping[str, sequence of 4 float], optional
        Initial state of pairs by name (:meth:`data_state` of a system this one continues, e.g. the
        settled stance's sole contacts): the impact model's memory of gap, sliding and impact speed.
    reference_speed_m_s : float
        The impact speed the pairs' restitution refers to (see the notes on the damping), m/s.
    fixed_margin_m : float, optional
        The margin of the pairs whose surface is fixed in space (the road; default ``margin_m``), m: only the
        body's own motion closes them, while a vehicle's pairs and those of two segments (struck apart or
        together by it) close at the vehicle's speed. Each switched-on pair costs at every step, in contact or
        not.
    """

    def __init__(self, mbs: Any, margin_m: float, period_s: float, friction_regularisation_m_s: float,
                 closing_speed_m_s: float = 15.0, initial_data: Mapping[str, Sequence[float]] | None = None,
                 reference_speed_m_s: float = MINIMUM_IMPACT_SPEED_M_S, fixed_margin_m: float | None = None) -> None:
        import exudyn as exu

        if GAP_KERNEL == "numpy":  # once per process (the warnings filter's default: once per place)
            warnings.warn(NUMPY_PATH_WARNING, HbexuWarning, stacklevel=1)
        fixed_margin_m = margin_m if fixed_margin_m is None else fixed_margin_m
        if not (margin_m > 0 and fixed_margin_m > 0 and period_s > 0 and friction_regularisation_m_s > 0):
            raise HbexuInputError(f"pair contacts need margins, period and friction regularisation > 0, got "
                                  f"{margin_m}, {fixed_margin_m}, {period_s}, {friction_regularisation_m_s}")
        self._mbs = mbs
        self.margin_m = float(margin_m)
        self.fixed_margin_m = float(fixed_margin_m)
        self.period_s = float(period_s)
        self._regularisation = float(friction_regularisation_m_s)
        self.closing_speed_m_s = float(closing_speed_m_s)
        self.reference_speed_m_s = float(reference_speed_m_s)
        self._initial_data = dict(initial_data or {})
        self._force = exu.OutputVariableType.Force
        self._states: NodeStates | None = None
        self._spheres: list[Sphere] = []
        self._sphere_ids: dict[int, int] = {}
        # each sphere's centre in its segment frame as the pool objects' markers take it (made once per sphere)
        self._centres: list[tuple[float, ...]] = []
        self._marker_bodies: dict[int, int] = {}
        self._surface_points: dict[int, list[Any]] = {}
        self._surfaces: list[TriangleSurface] = []
        self._placements: dict[tuple[Any, ...], _Placement] = {}
        # sphere-triangle pairs (sphere, surface, triangle, layer radius) and sphere-sphere pairs (sphere a,
        # sphere b, centre distance at which they touch), with their _Pair and design frequency
        self._st: list[tuple[int, int, int, float]] = []
        self._ss: list[tuple[int, int, float]] = []
        self._st_pairs: list[_Pair] = []
        self._ss_pairs: list[_Pair] = []
        self._frequency: list[float] = []
        self._ss_frequency: list[float] = []
        self._next_update = 0.0
        self._active: NDArray[np.bool_] = np.zeros(0, dtype=bool)
        self.late_activation_m = 0.0
        self._gaps: NDArray[np.float64] | None = None
        self._gaps_time = 0.0
        self._closing: NDArray[np.float64] | None = None
        # the gaps measured for the switching due at a time (the force samples read them first)
        self._due: tuple[float, NDArray[np.float64]] | None = None
        self.switchings = 0
        # the time integral of the switched-on pairs (pair seconds) up to _active_since, s
        self._switched_on_pair_s = 0.0
        self._active_since = 0.0
        self.dropped_layers = 0
        #: how many times a pair due to be switched on found its pool's objects all taken (it is served at a
        #: later switching; a late start shows in late_activation_m)
        self.pool_shortfalls = 0
        #: how many times a free pool object was moved to another placement
        self.object_moves = 0
        self._moved = False
        # the compiled gaps' tables (made on the first measurement, once the node states exist)
        self._kernel: Any = None

    # building -------------------------------------------------------------------------------------------
    def _sphere_id(self, sphere: Sphere) -> int:
        key = id(sphere)
        if key not in self._sphere_ids:
            self._sphere_ids[key] = len(self._spheres)
            self._spheres.append(sphere)
            self._centres.append(tuple(float(c) for c in sphere.centre_local_m))
        return self._sphere_ids[key]

    def _surface_id(self, surface: TriangleSurface) -> int:
        for index, known in enumerate(self._surfaces):
            if known is surface:
                return index
        self._surfaces.append(surface)
        return len(self._surfaces) - 1

    def _body(self, sphere: Sphere) -> int:
        marker = int(sphere.marker)
        if marker not in self._marker_bodies:  # Exudyn hands the whole marker over as a dict (1.7 us)
            self._marker_bodies[marker] = int(self._mbs.GetMarker(marker)["bodyNumber"])
        return self._marker_bodies[marker]

    def _triangle_points(self, surface_id: int) -> list[Any]:
        """Each triangle's corners of a surface as Exudyn takes them, made once for all the spheres' pairs."""
        import exudyn as exu

        if surface_id not in self._surface_points:
            self._surface_points[surface_id] = [exu.Vector3DList([list(p) for p in points])
                                                for points in self._surfaces[surface_id].triangles_m]
        return self._surface_points[surface_id]

    def _placement(self, kind: str, bodies: tuple[int, ...], surface_marker: Any = None, full: bool = False
                   ) -> tuple[Any, ...]:
        key = (kind, *bodies, None if surface_marker is None else int(surface_marker))
        if key not in self._placements:
            self._placements[key] = _Placement(kind, bodies, surface_marker)
        self._placements[key].full |= full
        return key

    def _law_parameters(self, law: ContactLaw, layer: Any, slowest: float) -> dict[str, Any]:
        return {"contactStiffness": layer.stiffness, "contactStiffnessExponent": layer.exponent,
                "restitutionCoefficient": law.restitution, "dynamicFriction": law.friction,
                "minimumImpactVelocity": slowest}

    def add_sphere_surface(self, sphere: Sphere, surface: TriangleSurface, law: ContactLaw, group: str,
                           bottoming: tuple[float, float] | None = None, full_pool: bool = False) -> None:
        """Pairs of one sphere with every triangle of a surface (one per triangle and layer); ``bottoming``
        (fraction of the radius, stiffness N/m) adds a linear layer from that penetration on; ``full_pool``
        gives every pair an object (a surface the whole body may lie on)."""
        sphere_id, surface_id = self._sphere_id(sphere), self._surface_id(surface)
        body = self._body(sphere)
        placement = self._placement("triangle", (body,), surface.marker, full=full_pool)
        slowest = minimum_impact_speed_m_s(law, sphere.mass_kg, self.reference_speed_m_s)
        centre = self._centres[sphere_id]
        frequency = design_frequency_rad_s(law, sphere.mass_kg)  # the same for every triangle
        layers = law.layers
        if bottoming is not None:
            layers = (*layers, Layer(bottoming[0] * sphere.radius_m, bottoming[1], 1.0))
        for triangle_index, (points, edges) in enumerate(zip(self._triangle_points(surface_id), surface.include_edges)):
            for layer_index, layer in enumerate(layers):
                if layer.onset_m > MAX_ONSET_FRACTION * sphere.radius_m:
                    self.dropped_layers += 1
                    continue
                radius = sphere.radius_m - layer.onset_m
                stop = layer_index >= len(law.layers)  # the bottoming stop: continuous across faces, edges and all
                parameters = {"sphereRadius": radius, "trianglePoints": points,
                              "includeEdges": 7 if stop else int(edges), **self._law_parameters(law, layer, slowest)}
                name = f"{sphere.segment}_s{sphere_id}_{surface.name}_t{triangle_index}_l{layer_index}"
                self._st.append((sphere_id, surface_id, triangle_index, radius))
                self._st_pairs.append(_Pair(name, group, placement, parameters, (centre,)))
                self._frequency.append(float(np.sqrt(layer.stiffness / sphere.mass_kg)) if stop else frequency)

    def add_sphere_pair(self, a: Sphere, b: Sphere, law: ContactLaw, group: str) -> None:
        """Pairs of two spheres of different segments (one per layer)."""
        ia, ib = self._sphere_id(a), self._sphere_id(b)
        bodies = (self._body(a), self._body(b))
        placement = self._placement("sphere", bodies)
        reduced_mass = a.mass_kg * b.mass_kg / (a.mass_kg + b.mass_kg)
        slowest = minimum_impact_speed_m_s(law, reduced_mass, self.reference_speed_m_s)
        centres = (self._centres[ia], self._centres[ib])
        frequency = design_frequency_rad_s(law, reduced_mass)
        for layer_index, layer in enumerate(law.layers):
            # the layer starts when the spheres overlap by its onset: both give it up in proportion to size
            total = a.radius_m + b.radius_m
            if layer.onset_m > MAX_ONSET_FRACTION * total:
                self.dropped_layers += 1
                continue
            radii = [r * (1.0 - layer.onset_m / total) for r in (a.radius_m, b.radius_m)]
            name = f"{a.segment}_s{ia}_{b.segment}_s{ib}_l{layer_index}"
            self._ss.append((ia, ib, float(sum(radii))))
            self._ss_pairs.append(_Pair(name, group, placement, {"spheresRadii": radii,
                                                            **self._law_parameters(law, layer, slowest)}, centres))
            self._ss_frequency.append(frequency)

    def finish(self) -> None:
        """Freeze the pair tables and add the pools' Exudyn objects (after the last pair is added)."""
        st = np.array(self._st, dtype=float).reshape(-1, 4)
        ss = np.array(self._ss, dtype=float).reshape(-1, 3)
        self._st_sphere, self._st_surface = st[:, 0].astype(np.int64), st[:, 1].astype(np.int64)
        self._st_triangle, self._st_radius = st[:, 2].astype(np.int64), st[:, 3]
        self._ss_a, self._ss_b, self._ss_touch = ss[:, 0].astype(np.int64), ss[:, 1].astype(np.int64), ss[:, 2]
        # the layers of two spheres share their centre distance: measured once per two spheres
        spheres, row = np.unique(ss[:, :2].astype(np.int64), axis=0, return_inverse=True)
        self._ss_spheres, self._ss_row = spheres.T.copy(), row.reshape(-1)
        self._pairs = self._st_pairs + self._ss_pairs
        self._design_frequency = np.array(self._frequency + self._ss_frequency, dtype=float)
        self._active = np.zeros(len(self._pairs), dtype=bool)
        fixed = np.array([self._surfaces[surface].node is None for surface in self._st_surface], dtype=bool)
        #: each pair's switching margin, m
        self._margins = np.concatenate([np.where(fixed, self.fixed_margin_m, self.margin_m),
                                        np.full(len(self._ss_pairs), self.margin_m)])
        self._initial = np.array([pair.name in self._initial_data for pair in self._pairs], dtype=bool)
        self._local = np.array([s.centre_local_m for s in self._spheres]).reshape(-1, 3)
        self._nodes = list(dict.fromkeys(s.node for s in self._spheres))
        self._sphere_rows = np.array([self._nodes.index(s.node) for s in self._spheres], dtype=np.int64)
        self._finish_triangles()
        self._add_pool_objects()
        names = list(dict.fromkeys(pair.group for pair in self._pairs))
        self._group_of = np.array([names.index(pair.group) for pair in self._pairs], dtype=np.int64)
        #: the switched-on pairs of each group
        self._group_active: dict[str, NDArray[np.int64]] = {name: np.zeros(0, dtype=np.int64) for name in names}

    def _finish_triangles(self) -> None:
        """Per body that carries surfaces: its triangles' planes and in-plane outward edge normals (for the
        gaps), and each sphere-triangle pair's place in that body's sphere-by-triangle table."""
        offsets = np.cumsum([0] + [len(s.triangles_m) for s in self._surfaces])
        self._st_triangle_global = offsets[self._st_surface] + self._st_triangle
        self._bodies = []
        flat = np.zeros(len(self._st_sphere), dtype=np.int64)
        start = 0
        spheres = len(self._spheres)
        def body(surface: TriangleSurface) -> int | None:
            return None if surface.node is None else int(surface.node)

        for key in dict.fromkeys(body(surface) for surface in self._surfaces):
            members = [i for i, surface in enumerate(self._surfaces) if body(surface) == key]
            node = self._surfaces[members[0]].node
            corners, normal, outward = _triangle_frames(np.concatenate([self._surfaces[i].triangles_m
                                                                         for i in members]))
            first = {i: sum(len(self._surfaces[j].triangles_m) for j in members[:k]) for k, i in enumerate(members)}
            on_body = np.isin(self._st_surface, members)
            local = np.array([first[i] for i in self._st_surface[on_body]], dtype=np.int64) + self._st_triangle[on_body]
            flat[on_body] = start + self._st_sphere[on_body] * len(normal) + local
            start += spheres * len(normal)
            # edge normals ordered edge by edge (all first edges, then all second, all third): the farthest
            # edge is then the larger of three column blocks (numpy reduces a short last axis slowly)
            self._bodies.append((node, normal.T.copy(), np.einsum("ij,ij->i", normal, corners[:, 0]),
                                 outward.transpose(1, 0, 2).reshape(-1, 3).T.copy(),
                                 np.einsum("ijk,ijk->ji", outward, corners).ravel()))
        self._st_flat = flat

    def _add_pool_objects(self) -> None:
        """Each kind's pool of Exudyn objects, switched off: an object for each pair with an initial state (its
        data node starts from that state), free ones for every other pair of the full placements, the rest of
        the pool spread over the other placements in turn (no placement gets more than its pairs)."""
        for index, pair in enumerate(self._pairs):
            self._placements[pair.placement].pairs.append(index)
        self._pair_slot = np.full(len(self._pairs), -1, dtype=np.int64)
        objects: list[int] = []
        self._slot_markers: list[tuple[Any, ...]] = []
        self._slot_data: list[Any] = []
        self._slot_placement: list[_Placement] = []
        self._kind_placements = {kind: [p for p in self._placements.values() if p.kind == kind]
                                 for kind in ("triangle", "sphere")}
        for places in self._kind_placements.values():
            placed = {id(place): 0 for place in places}
            for place in places:
                for pair in place.pairs:
                    if self._initial[pair]:
                        self._pair_slot[pair] = self._add_pool_object(objects, place, self._pairs[pair],
                                                                      self._initial_data[self._pairs[pair].name])
                        placed[id(place)] += 1
            spare = pool_size(sum(len(place.pairs) for place in places if not place.full)) - \
                sum(placed[id(place)] for place in places if not place.full)
            for place in places:
                for _ in range(len(place.pairs) - placed[id(place)] if place.full else 0):
                    place.free.append(self._add_pool_object(objects, place, self._pairs[place.pairs[0]], None))
            while spare > 0:
                for place in places:
                    if spare > 0 and not place.full and placed[id(place)] < len(place.pairs):
                        place.free.append(self._add_pool_object(objects, place, self._pairs[place.pairs[0]], None))
                        placed[id(place)] += 1
                        spare -= 1
        self._slot_object = np.array(objects, dtype=np.int64)

    def _add_pool_object(self, objects: list[int], place: _Placement, pair: _Pair, state: Sequence[float] | None
                         ) -> int:
        """One pool object on a placement with its own markers on the segments (at ``pair``'s sphere centres) and
        its data node (``state``, or a positive gap: not in contact), appended to ``objects``; returns its slot."""
        from exudyn.itemInterface import (MarkerBodyRigid, NodeGenericData, ObjectContactSphereSphere,
                                          ObjectContactSphereTriangle)

        slot = len(objects)
        label = f"{place.kind}_pair_object{slot}"
        markers = tuple(self._mbs.AddMarker(MarkerBodyRigid(name=f"{label}_marker{i}", bodyNumber=body,
                                                            localPosition=list(position)))
                        for i, (body, position) in enumerate(zip(place.bodies, pair.marker_positions_m)))
        node = self._mbs.AddNode(NodeGenericData(name=f"{label}_data", numberOfDataCoordinates=4,
                                                 initialCoordinates=[float(v) for v in state or (1.0, 0.0, 0.0, 0.0)]))
        item = ObjectContactSphereTriangle if place.kind == "triangle" else ObjectContactSphereSphere
        objects.append(int(self._mbs.AddObject(item(name=label, markerNumbers=self._object_markers(markers, place),
                                                    nodeNumber=node, frictionProportionalZone=self._regularisation,
                                                    impactModel=2, activeConnector=False, **pair.parameters))))
        self._slot_markers.append(markers)
        self._slot_data.append(node)
        self._slot_placement.append(place)
        return slot

    @staticmethod
    def _object_markers(markers: tuple[Any, ...], place: _Placement) -> list[Any]:
        return [*markers, place.surface_marker] if place.kind == "triangle" else list(markers)

    @property
    def count(self) -> int:
        """Number of pairs."""
        return len(self._pairs)

    @property
    def object_count(self) -> int:
        """Number of Exudyn pair objects (the pools')."""
        return len(self._slot_object)

    @property
    def objects(self) -> NDArray[np.int64]:
        """The Exudyn pair objects (the pools'), switched on or off."""
        return self._slot_object.copy()

    @property
    def active_count(self) -> int:
        """Pairs switched on now."""
        return int(self._active.sum())

    def mean_switched_on(self, t: float) -> float:
        """Pairs switched on on average from the first switching to ``t`` (s), each costing at every step, in
        contact or not (0 before any time has passed)."""
        return (self._switched_on_pair_s + self.active_count * (t - self._active_since)) / t if t > 0 else 0.0

    def data_state(self) -> dict[str, tuple[float, ...]]:
        """The current state of every pair in contact (gap < 0), by pair name (see ``initial_data``)."""
        import exudyn as exu

        state = {}
        for pair in np.flatnonzero(self._active):
            node = self._slot_data[self._pair_slot[pair]]
            values = tuple(float(v) for v in self._mbs.GetNodeOutput(node, exu.OutputVariableType.Coordinates))
            if values[0] < 0:
                state[self._pairs[pair].name] = values
        return state

    # switching ------------------------------------------------------------------------------------------
    @property
    def states(self) -> NodeStates:
        """The node states of the spheres' segments and of the moving surfaces (after ``Assemble``)."""
        if self._states is None:
            moving = [surface.node for surface in self._surfaces if surface.node is not None]
            self._states = NodeStates(self._mbs, list(dict.fromkeys(self._nodes + moving)))
        return self._states

    def _state_pose(self, node: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        states = self.states
        states.read()
        row = states.index(node)
        return states.positions_m[row], states.rotations[row]

    def sphere_centres_m(self) -> NDArray[np.float64]:
        """Global centres of every sphere now, (n, 3), m."""
        states = self.states
        states.read()
        rows = self._sphere_rows
        return np.take(states.positions_m, rows, axis=0) + \
            np.einsum("nij,nj->ni", np.take(states.rotations, rows, axis=0), self._local)

    def _triangles_global(self) -> NDArray[np.float64]:
        parts = []
        for surface in self._surfaces:
            if surface.node is None:
                parts.append(surface.triangles_m)
            else:
                position, rotation = self._state_pose(surface.node)
                parts.append(np.einsum("ij,ntj->nti", rotation, surface.triangles_m) + position)
        return np.concatenate(parts) if parts else np.zeros((0, 3, 3))

    def gaps_m(self) -> NDArray[np.float64]:
        """Every pair's surface gap now, m: a lower bound for sphere-triangle pairs (the distance to the
        triangle's plane combined with that outside its farthest edge), exact for sphere pairs.

        In one compiled call where the extension is built and the nodes are rotation-vector nodes (about 9 us
        against 90 us for the pedestrian-van case's 3 787 pairs), else :meth:`gaps_numpy_m`."""
        states = self.states
        states.read()
        if _gapkernel is None or states.total_coordinates.shape[1] != 6:
            return self.gaps_numpy_m()
        if self._kernel is None:  # checked and copied once: the tables do not change during a run
            self._kernel = _gapkernel.tables(len(states.nodes), *self._kernel_arrays())
        gaps = np.empty(len(self._pairs))
        _gapkernel.gaps(self._kernel, states.total_coordinates, gaps)
        return gaps

    def _kernel_arrays(self) -> tuple[NDArray[Any], ...]:
        """The tables of :meth:`gaps_numpy_m` as the compiled gaps take them (``_gapkernel.tables``): per sphere
        its node row and local centre, per body its state row (-1: fixed) and first triangle, per triangle its
        plane, its edge normals edge by edge, per pair its place in the tables and its radius or touching
        distance."""
        states = self.states
        rows, counts = [], []
        normals, plane_offsets, outward, edge_offsets = [np.zeros((0, 3))], [np.zeros(0)], [np.zeros((0, 3, 3))], \
            [np.zeros((0, 3))]
        for node, normal, planes, edges, edge_planes in self._bodies:
            n = len(planes)
            rows.append(-1 if node is None else states.index(node))
            counts.append(n)
            normals.append(normal.T)
            plane_offsets.append(planes)
            outward.append(edges.T.reshape(3, n, 3).transpose(1, 0, 2))  # columns edge by edge -> (triangle, edge)
            edge_offsets.append(edge_planes.reshape(3, n).T)
        tables = (self._sphere_rows, self._local, np.array(rows, dtype=np.int64),
                  np.cumsum([0] + counts, dtype=np.int64), np.concatenate(normals), np.concatenate(plane_offsets),
                  np.concatenate(outward), np.concatenate(edge_offsets), self._st_flat, self._st_radius,
                  self._ss_spheres[0], self._ss_spheres[1], self._ss_row, self._ss_touch)
        return tuple(np.ascontiguousarray(table) for table in tables)

    def gaps_numpy_m(self) -> NDArray[np.float64]:
        """:meth:`gaps_m` in numpy: per body that carries triangles, the bound of every sphere to every triangle
        is two small matrix products (sphere centres in the body frame against the planes and against the edge
        normals)."""
        centres = self.sphere_centres_m()
        tables = []
        for node, normals, plane_offsets, outward, edge_offsets in self._bodies:
            points = centres
            if node is not None:  # the centres in the frame of the body the triangles are fixed to
                position, rotation = self._state_pose(node)
                points = (centres - position) @ rotation
            plane = points @ normals - plane_offsets
            edges = points @ outward - edge_offsets
            count = len(plane_offsets)
            outside = np.maximum(np.maximum(edges[:, :count], edges[:, count:2 * count]), edges[:, 2 * count:])
            np.maximum(outside, 0.0, out=outside)
            tables.append(np.sqrt(plane * plane + outside * outside).ravel())
        st = np.concatenate(tables)[self._st_flat] - self._st_radius if tables else np.zeros(0)
        difference = np.take(centres, self._ss_spheres[0], axis=0) - np.take(centres, self._ss_spheres[1], axis=0)
        ss = np.take(np.sqrt(np.einsum("ij,ij->i", difference, difference)), self._ss_row) - self._ss_touch
        return np.concatenate([st, ss])

    def update(self, t: float, force: bool = False) -> None:
        """Switch pairs on and off by proximity (always when ``force``; the initial switching also switches
        on the pairs with an initial state, in contact).

        A pair is switched on inside its margin, or sooner when it closed so fast over the last period that
        it would cross the margin within :data:`FAST_PAIR_LEAD_PERIODS` periods. The next switching comes after
        ``period_s``, or later while every pair that is off is so far away that it cannot close its gap at
        ``closing_speed_m_s`` (or the fastest closing seen, if faster) before then (at most 10 periods).
        """
        gaps = self._due_gaps_m(t, force)
        if gaps is None:
            return
        if self._gaps is not None and t > self._gaps_time:
            self._closing = (self._gaps - gaps) / (t - self._gaps_time)
        self._gaps, self._gaps_time = gaps, t
        # a pair closing faster than the margin allows for (a struck foot whipping past the other at twice the
        # vehicle's speed) is switched on FAST_PAIR_LEAD_PERIODS ahead at the speed it closed at
        wanted, largest, nearest, differs = switching(gaps, self._margins, self._closing,
                                                      FAST_PAIR_LEAD_PERIODS * self.period_s,
                                                      self._initial if force else None, self._active)
        fastest = self.closing_speed_m_s if self._closing is None else max(self.closing_speed_m_s, largest)
        quiet = nearest / fastest
        self._next_update = t + min(max(0.5 * quiet, self.period_s), 10 * self.period_s)
        if force or differs:
            self._switched_on_pair_s += self.active_count * (t - self._active_since)
            self._active_since = t
            self._switch(wanted, gaps, force)

    def _due_gaps_m(self, t: float, force: bool = False) -> NDArray[np.float64] | None:
        """Every pair's gap at ``t`` when a switching is due then (always when ``force``), else None; measured
        once per time (a forced switching measures anew)."""
        if not force and t + 1e-12 < self._next_update:
            return None
        if force or self._due is None or self._due[0] != t:
            self._due = (t, self.gaps_m())
        return self._due[1]

    def _switch(self, wanted: NDArray[np.bool_], gaps: NDArray[np.float64], force: bool) -> None:
        """Switch off the pairs no longer wanted, then on the wanted ones, the nearest first (should a pool run
        short), and note a late start and the switched-on objects of each group."""
        off = np.flatnonzero(self._active & ~wanted)
        for pair in off:
            self._switch_off(int(pair))
        due = np.flatnonzero(wanted & ~self._active)
        due = due[np.argsort(gaps[due], kind="stable")]
        served = np.array([pair for pair in due if self._switch_on(int(pair))], dtype=np.int64)
        self.pool_shortfalls += len(due) - len(served)
        # a pair switched on already penetrating started late (its lower-bound gap is below zero then); a forced
        # (initial) switching finds the resting contacts
        late = served[gaps[served] < 0.0]
        if len(late) and not force:
            self.late_activation_m = max(self.late_activation_m, self._deepest_m(late))
        if self._moved and self._mbs.systemIsConsistent:
            # a moved object's forces go to its new segments only once Exudyn's coordinate lists know them
            self._mbs.AssembleLTGLists()
        self._moved = False
        self.switchings += len(off) + len(served)
        if len(off) or len(served) or force:
            active = np.flatnonzero(self._active)
            self._group_active = {name: active[self._group_of[active] == index]
                                  for index, name in enumerate(self._group_active)}

    def _switch_on(self, pair: int) -> bool:
        """Switch a pair on, on its own object or a free one of its pool (False: the pool has none free)."""
        slot = int(self._pair_slot[pair])
        if slot < 0:
            slot = self._free_object(self._placements[self._pairs[pair].placement])
            if slot < 0:
                return False
            self._assign(slot, pair)
        self._mbs.SetObjectParameter(int(self._slot_object[slot]), "activeConnector", True)
        self._active[pair] = True
        return True

    def _free_object(self, place: _Placement) -> int:
        """A free pool object on ``place``: one placed there, or else one moved there from the placement of the
        same kind with the most free objects (-1: the pool has none free)."""
        if place.free:
            return place.free.pop()
        donor = max(self._kind_placements[place.kind], key=lambda other: len(other.free))
        if not donor.free:
            return -1
        slot = donor.free.pop()
        for marker, body in zip(self._slot_markers[slot], place.bodies):
            self._mbs.SetMarkerParameter(marker, "bodyNumber", body)
        if place.kind == "triangle":
            self._mbs.SetObjectParameter(int(self._slot_object[slot]), "markerNumbers",
                                         self._object_markers(self._slot_markers[slot], place))
        self._slot_placement[slot] = place
        self.object_moves += 1
        self._moved = True
        return slot

    def _assign(self, slot: int, pair: int) -> None:
        """Give a free pool object to a pair: its markers to the sphere centres, the pair's parameters."""
        spec = self._pairs[pair]
        for marker, position in zip(self._slot_markers[slot], spec.marker_positions_m):
            self._mbs.SetMarkerParameter(marker, "localPosition", list(position))
        item = int(self._slot_object[slot])
        for name, value in spec.parameters.items():
            self._mbs.SetObjectParameter(item, name, value)
        self._pair_slot[pair] = slot

    def _switch_off(self, pair: int) -> None:
        """Switch a pair off and free its object (it is out of contact: its gap is above the margin)."""
        slot = int(self._pair_slot[pair])
        self._mbs.SetObjectParameter(int(self._slot_object[slot]), "activeConnector", False)
        self._slot_placement[slot].free.append(slot)
        self._pair_slot[pair] = -1
        self._active[pair] = False

    def _deepest_m(self, pairs: NDArray[np.int64]) -> float:
        """The deepest exact penetration among some pairs (indices into the pair table), m (0 if none)."""
        centres = self.sphere_centres_m()
        depth = [0.0]
        st = pairs[pairs < len(self._st_sphere)]
        if len(st):
            triangles = self._triangles_global()[self._st_triangle_global[st]]
            distance = _point_triangle_distance(centres[self._st_sphere[st]], triangles)
            depth.append(float(np.max(self._st_radius[st] - distance)))
        ss = pairs[pairs >= len(self._st_sphere)] - len(self._st_sphere)
        if len(ss):
            distance = np.linalg.norm(centres[self._ss_a[ss]] - centres[self._ss_b[ss]], axis=1)
            depth.append(float(np.max(self._ss_touch[ss] - distance)))
        return max(depth)

    def striking_frequency_rad_s(self, speed_m_s: float, within_s: float = np.inf) -> float:
        """The highest design frequency (:func:`design_frequency_rad_s`) of the switched-on pairs that closed
        faster than ``speed_m_s`` over the last switching period and, at that closing speed, touch within
        ``within_s`` or already do: a strike in progress (0 when none)."""
        if self._closing is None:
            return 0.0
        if _gapkernel is not None:  # the same to the last bit (tested)
            return _gapkernel.striking(self._active, self._closing, self._gaps, self._design_frequency, speed_m_s,
                                       within_s)
        return self.striking_frequency_numpy_rad_s(speed_m_s, within_s)

    def striking_frequency_numpy_rad_s(self, speed_m_s: float, within_s: float = np.inf) -> float:
        """:meth:`striking_frequency_rad_s` in numpy (after a first switching)."""
        striking = self._active & (self._closing > speed_m_s) & (self._gaps < self._closing * within_s)
        return float(self._design_frequency[striking].max(initial=0.0))

    def group_force_N(self, group: str, t: float) -> NDArray[np.float64]:
        """Sum of the contact forces of a group's switched-on pairs on their spheres at time ``t`` (the state
        Exudyn has now), global frame, N. When a switching is due at ``t`` its gaps are measured here already
        and only the pairs whose gap bound is below :data:`TOUCHING_M` are read: the others are apart and carry
        no force (a pair object pushes only at a negative gap)."""
        pairs = self._group_active.get(group)
        if pairs is None or not len(pairs):
            return np.zeros(3)
        gaps = self._due_gaps_m(t)
        if gaps is not None:
            pairs = pairs[gaps[pairs] < TOUCHING_M]
            if not len(pairs):
                return np.zeros(3)
        output, force = self._mbs.GetObjectOutput, self._force
        objects = self._slot_object[self._pair_slot[pairs]].tolist()
        total = np.array(output(objects[0], force), dtype=float)
        for index in objects[1:]:  # in order, as numpy sums a stack of rows (the same to the last bit)
            total = total + output(index, force)
        return total


def switching(gaps: NDArray[np.float64], margins: NDArray[np.float64], closing: NDArray[np.float64] | None,
              lead_s: float, initial: NDArray[np.bool_] | None, active: NDArray[np.bool_]
              ) -> tuple[NDArray[np.bool_], float, float, bool]:
    """Which pairs a switching wants on: inside their margin, or closing so fast (``closing``, m/s) that they would
    cross it within ``lead_s``, or (``initial``) starting in contact. Returns (wanted, the largest closing speed
    and at least 0, the nearest gap of a pair not wanted or inf, whether wanted differs from ``active``); compiled
    where the extension is built (the same to the last bit: tested), else :func:`switching_numpy`."""
    if _gapkernel is None:
        return switching_numpy(gaps, margins, closing, lead_s, initial, active)
    wanted = np.empty(len(gaps), dtype=bool)
    largest, nearest, differs = _gapkernel.switching(gaps, margins, closing, lead_s, initial, active, wanted)
    return wanted, largest, nearest, differs


def switching_numpy(gaps: NDArray[np.float64], margins: NDArray[np.float64], closing: NDArray[np.float64] | None,
                    lead_s: float, initial: NDArray[np.bool_] | None, active: NDArray[np.bool_]
                    ) -> tuple[NDArray[np.bool_], float, float, bool]:
    """:func:`switching` in numpy."""
    wanted = gaps < margins
    largest = 0.0
    if closing is not None:
        wanted |= gaps < lead_s * closing
        largest = float(closing.max(initial=0.0))
    if initial is not None:
        wanted |= initial
    return wanted, largest, float(np.min(gaps, where=~wanted, initial=np.inf)), not np.array_equal(wanted, active)


def _triangle_frames(triangles: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
    """Corners (n, 3, 3), unit normals (n, 3) and in-plane outward unit edge normals (n, 3, 3) of
    counter-clockwise triangles: the distance of a point to a triangle is at least the distance to its
    plane combined with the distance outside the edge it is farthest outside of (used as a cheap bound)."""
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    normal = np.cross(b - a, c - a)
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    edges = np.stack([b - a, c - b, a - c], axis=1)
    outward = np.cross(edges, normal[:, None, :])
    outward /= np.linalg.norm(outward, axis=2)[:, :, None]
    return np.stack([a, b, c], axis=1), normal, outward


def _point_triangle_distance(points: NDArray[np.float64], triangles: NDArray[np.float64]) -> NDArray[np.float64]:
    """Distance of each point (n, 3) to its triangle (n, 3, 3), m (closest point on the triangle, edges
    included; Ericson, Real-Time Collision Detection, 5.1.5, vectorised)."""
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    ab, ac, ap = b - a, c - a, points - a
    d1, d2 = np.einsum("ij,ij->i", ab, ap), np.einsum("ij,ij->i", ac, ap)
    bp = points - b
    d3, d4 = np.einsum("ij,ij->i", ab, bp), np.einsum("ij,ij->i", ac, bp)
    cp = points - c
    d5, d6 = np.einsum("ij,ij->i", ab, cp), np.einsum("ij,ij->i", ac, cp)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        denominator = va + vb + vc
        v = np.where(denominator != 0, vb / denominator, 0.0)
        w = np.where(denominator != 0, vc / denominator, 0.0)
        closest = a + v[:, None] * ab + w[:, None] * ac  # inside the face
        # vertex and edge regions, in Ericson's order (later assignments only where still unassigned)
        region = np.zeros(len(points), dtype=bool)

        def assign(mask: NDArray[np.bool_], point: NDArray[np.float64]) -> None:
            nonlocal closest, region
            mask = mask & ~region
            closest = np.where(mask[:, None], point, closest)
            region |= mask

        assign((d1 <= 0) & (d2 <= 0), a)
        assign((d3 >= 0) & (d4 <= d3), b)
        t_ab = np.where(d1 - d3 != 0, d1 / (d1 - d3), 0.0)
        assign((vc <= 0) & (d1 >= 0) & (d3 <= 0), a + t_ab[:, None] * ab)
        assign((d6 >= 0) & (d5 <= d6), c)
        t_ac = np.where(d2 - d6 != 0, d2 / (d2 - d6), 0.0)
        assign((vb <= 0) & (d2 >= 0) & (d6 <= 0), a + t_ac[:, None] * ac)
        t_bc = np.where((d4 - d3) + (d5 - d6) != 0, (d4 - d3) / ((d4 - d3) + (d5 - d6)), 0.0)
        assign((va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0), b + t_bc[:, None] * (c - b))
    return np.linalg.norm(points - closest, axis=1)
