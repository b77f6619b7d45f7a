"""What runs between the solver's step chunks of an impact: pair switching, the hold's release, force
and energy samples, and the divergence check (Exudyn has no sensor for these).

The solver stops every ``period_s`` (:func:`hbexu.simulation.run` with ``between``), so this Python code
runs about a thousand times per simulated second, not after every step.
"""

from __future__ import annotations

import math
import time
from typing import Any, Callable, Mapping

import numpy as np

from hbexu.connectors.hold import release
from hbexu.contact.pairs import PairContacts
from hbexu.scenarios.checks import ENERGY_TOLERANCE_J, ENERGY_TOLERANCE_RELATIVE
from hbexu.scenarios.to_rest import RestWatch
from hbexu.versions import gap_kernel

_kernel = gap_kernel()

#: time-step refinement during strikes (see StepRecorder.step_divisor). 12 steps per radian of the stiffest
#: striking contact (75 per period; velocity Verlet's phase error (w h)^2 / 24 is then 0.03 %): the validation
#: impact's head peak is within 0.4 % of that with 32 (0.3 % for the smallest and largest subject) and within
#: 0.35 % of the half-step run, with 21 % fewer steps (README, Performance)
STRIKE_SPEED_M_S = 0.5
STEPS_PER_STRIKE_RADIAN = 12.0
MAX_STEP_DIVISOR = 4
#: a closing pair strikes from this many switching periods before it touches (at its closing speed)
STRIKE_LEAD_PERIODS = 2.0


class StepRecorder:
    """The ``between`` function of an impact run.

    Parameters
    ----------
    pairs : PairContacts
        Switched by proximity at every call.
    nodes : Mapping[str, Any]
        Body nodes by segment, for the energy samples and the divergence check.
    masses_kg, inertias_kg_m2 : Mapping[str, ...]
        Segment mass and inertia about the CG (segment frame), for the kinetic energy.
    gravity_m_s2 : float
        Magnitude of gravity (along -z), for the potential energy.
    period_s : float
        Time between two calls, s.
    hold : Mapping[str, Any]
        Posture-hold connectors, released at ``release_time_s``.
    vehicle_node : Any or None
        The vehicle's node, whose speed enters the work done on the body.
    end_time_s : float
        For progress reports.
    report : callable, optional
        Called with a progress line every tenth of the end time.
    vehicle_force_from_pairs : bool
        Sample the body-vehicle pair forces (when the vehicle's own balance does not give them, as for a
        vehicle on a prescribed joint).
    time_step_s : float
        The solver's time step, s (for the refinement during strikes).
    """

    def __init__(self, pairs: PairContacts, nodes: Mapping[str, Any], masses_kg: Mapping[str, float],
                 inertias_kg_m2: Mapping[str, np.ndarray], gravity_m_s2: float, period_s: float,
                 hold: Mapping[str, Any], release_time_s: float, vehicle_node: Any, end_time_s: float,
                 report: Callable[[str], None] | None = None, vehicle_force_from_pairs: bool = True,
                 time_step_s: float = 1e-4, rest_watch: RestWatch | None = None) -> None:
        self._time_step_s = time_step_s
        self.pairs = pairs
        self.period_s = period_s
        self._nodes = dict(nodes)
        self._mass = np.array([masses_kg[n] for n in self._nodes])
        self._total_mass = float(self._mass.sum())
        self._inertia = np.array([inertias_kg_m2[n] for n in self._nodes])
        self._g = gravity_m_s2
        self._hold = hold
        self.release_time_s = release_time_s
        self.released_at_s: float | None = None
        self._vehicle = vehicle_node
        self._vehicle_from_pairs = vehicle_force_from_pairs
        self._end = end_time_s
        self._report = report
        self._next_report = 0.1 * end_time_s
        self._started = time.perf_counter()
        self.diverged: str | None = None
        #: why the run was stopped as physically broken (online energy check), or None
        self.broken: str | None = None
        #: the work the vehicle has done on the body so far (J), when the vehicle's own balance gives it
        self.vehicle_work: Callable[[], float] | None = None
        self._initial_energy = 0.0
        self._largest_work = 0.0
        self.time_s: list[float] = []
        self.head_vehicle_force_N: list[np.ndarray] = []
        self.body_vehicle_force_N: list[np.ndarray] = []
        self.road_force_N: list[np.ndarray] = []
        self.head_road_force_N: list[np.ndarray] = []
        #: stops the run once the body is at rest (:class:`hbexu.scenarios.to_rest.RestWatch`), or None
        self.rest_watch = rest_watch
        self.kinetic_energy_J: list[float] = []
        self.potential_energy_J: list[float] = []
        self.max_segment_speed_m_s: list[float] = []
        self.body_cg_speed_m_s: list[float] = []
        self.refined_time_s = 0.0
        self._rows: np.ndarray | None = None

    def at_rest(self) -> bool:
        """Whether the run stopped because the body came to rest (a run to rest is then complete)."""
        return self.rest_watch is not None and self.rest_watch.rest_time_s is not None

    def step_divisor(self) -> int:
        """How finely to step the next chunk: while a contact strikes (a switched-on pair closed faster than
        :data:`STRIKE_SPEED_M_S` over the last chunk and touches, or will within :data:`STRIKE_LEAD_PERIODS`
        chunks at that speed), the time step is divided so that the stiffest striking contact gets at least
        :data:`STEPS_PER_STRIKE_RADIAN` steps per radian of its natural frequency, by at most
        :data:`MAX_STEP_DIVISOR`. Pairs that merely approach inside the switching margin are not refined: the
        step is fine for their free motion."""
        frequency = self.pairs.striking_frequency_rad_s(STRIKE_SPEED_M_S, STRIKE_LEAD_PERIODS * self.period_s)
        divisor = min(max(math.ceil(frequency * self._time_step_s * STEPS_PER_STRIKE_RADIAN), 1), MAX_STEP_DIVISOR)
        if divisor > 1:
            self.refined_time_s += self.period_s
        return divisor

    def energies_J(self, mbs: Any) -> tuple[float, float, float, float]:
        """Kinetic and potential energy of the body now (J), its fastest segment CG speed and its whole-body CG
        speed (m/s): one compiled call for rotation-vector nodes where the extension is built (the same to
        rounding: tested), numpy otherwise (:meth:`energies_numpy`)."""
        states = self.pairs.states
        states.read()
        rows = self._rows if self._rows is not None else \
            np.array([states.index(node) for node in self._nodes.values()], dtype=np.int64)
        self._rows = rows
        if _kernel is not None and states.total_coordinates.shape[1] == 6:
            return _kernel.energies(states.total_coordinates, states.velocities_and_rates, rows, self._mass,
                                    self._inertia, self._g)
        return self.energies_numpy()

    def energies_numpy(self) -> tuple[float, float, float, float]:
        """:meth:`energies_J` in numpy, at the state last read."""
        states, rows = self.pairs.states, self._rows
        velocity = np.take(states.velocities_m_s, rows, axis=0)
        omega = np.take(states.angular_velocities_local_rad_s, rows, axis=0)
        speed2 = np.einsum("ij,ij->i", velocity, velocity)
        spin = float(np.einsum("ij,ij->", omega, np.einsum("nij,nj->ni", self._inertia, omega)))
        kinetic = 0.5 * (float(self._mass @ speed2) + spin)
        potential = self._g * float(self._mass @ np.take(states.positions_m[:, 2], rows))
        momentum = self._mass @ velocity
        body_speed = math.sqrt(float(momentum @ momentum)) / self._total_mass
        return kinetic, potential, math.sqrt(float(speed2.max())), body_speed

    def sample(self, mbs: Any, t: float) -> None:
        """Record the contact forces and energies now (the first call sets the initial energy)."""
        self.time_s.append(t)
        force = self.pairs.group_force_N
        self.head_vehicle_force_N.append(force("head_vehicle", t))
        if self._vehicle_from_pairs:
            self.body_vehicle_force_N.append(force("body_vehicle", t))
        head_road = force("head_road", t)
        self.head_road_force_N.append(head_road)
        self.road_force_N.append(force("body_road", t) + head_road)
        kinetic, potential, fastest, body = self.energies_J(mbs)
        self.kinetic_energy_J.append(kinetic)
        self.potential_energy_J.append(potential)
        if len(self.kinetic_energy_J) == 1:
            self._initial_energy = kinetic + potential
        self.max_segment_speed_m_s.append(fastest)
        self.body_cg_speed_m_s.append(body)

    def __call__(self, mbs: Any, t: float) -> bool:
        states = self.pairs.states
        states.read()
        if not np.isfinite(states.coordinates).all():
            import exudyn as exu

            bad = [name for name, node in self._nodes.items() if not np.all(np.isfinite(
                mbs.GetNodeOutput(node, exu.OutputVariableType.Coordinates)))]
            self.diverged = f"non-finite coordinates of {', '.join(bad) or 'the system'} at t = {t:.6g} s"
            return False
        self.sample(mbs, t)
        if self.vehicle_work is not None:
            work = self.vehicle_work()
            excess = self.kinetic_energy_J[-1] + self.potential_energy_J[-1] - self._initial_energy - work
            self._largest_work = max(self._largest_work, abs(work))
            tolerance = ENERGY_TOLERANCE_RELATIVE * self._largest_work + ENERGY_TOLERANCE_J
            if excess > tolerance:
                self.broken = (f"the body gained {excess:.1f} J more than the vehicle gave it (tolerance "
                               f"{tolerance:.1f} J) at t = {t:.4f} s")
                return False
        if self.released_at_s is None and t + 1e-12 >= self.release_time_s:
            release(mbs, self._hold)
            self.released_at_s = t
        if self.rest_watch is not None and self.released_at_s is not None and \
                self.rest_watch(t, self.body_cg_speed_m_s[-1], self.max_segment_speed_m_s[-1]):
            return False
        self.pairs.update(t)
        if self._report and t >= self._next_report - 1e-12:
            self._next_report += 0.1 * self._end
            self._report(f"  t = {t:.3f} s of {self._end:.3f} s ({time.perf_counter() - self._started:.1f} s wall)")
        return True
