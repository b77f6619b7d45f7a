"""Running an assembled system: solver settings, timing, and failures that keep what was computed."""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from typing import Any, Callable, Sequence

import numpy as np

from hbexu.errors import HbexuInputError, SolverFailure

#: implicit generalized-alpha (solves algebraic equations too); explicit Runge-Kutta 4 and velocity Verlet
#: (no algebraic equations). Which model formulation each runs: :func:`hbexu.assembly.formulation.formulation_for`
IMPLICIT_SOLVERS = ("generalized_alpha",)
EXPLICIT_SOLVERS = ("rk44", "velocity_verlet")
SOLVERS = IMPLICIT_SOLVERS + EXPLICIT_SOLVERS


@dataclass(frozen=True)
class SolverSettings:
    """Time integration of a simulation.

    Attributes
    ----------
    end_time_s : float
        Simulated time, s.
    time_step_s : float
        Constant time step, s.
    sample_rate_hz : float
        Sensor sampling rate, Hz (10 kHz at least for CFC 1000 channels).
    spectral_radius : float
        Numerical damping of generalized-alpha (1: none; 0.9 is Exudyn's default).
    newton_relative_tolerance : float
        Relative tolerance of Newton's method (implicit solver).
    solver : {"generalized_alpha", "rk44", "velocity_verlet"}
        Implicit generalized-alpha, or explicit RK44 or velocity Verlet (these need a model without
        constraints: the formulation :func:`hbexu.assembly.formulation.formulation_for` gives them).
    """

    end_time_s: float = 0.3
    time_step_s: float = 1e-4
    sample_rate_hz: float = 10_000.0
    spectral_radius: float = 0.9
    newton_relative_tolerance: float = 1e-8
    solver: str = "generalized_alpha"

    def __post_init__(self) -> None:
        checks = {
            "end_time_s": (self.end_time_s, 0.0, 100.0),
            "time_step_s": (self.time_step_s, 1e-7, 1e-2),
            "sample_rate_hz": (self.sample_rate_hz, 1.0, 1e6),
            "spectral_radius": (self.spectral_radius, 0.0, 1.0),
            "newton_relative_tolerance": (self.newton_relative_tolerance, 1e-14, 1e-2),
        }
        for label, (value, low, high) in checks.items():
            if not (isinstance(value, (int, float)) and low <= value <= high) or (label == "end_time_s" and value <= 0):
                raise HbexuInputError(f"solver setting {label} must be in ({low}, {high}], got {value!r}")
        if self.time_step_s > self.end_time_s:
            raise HbexuInputError(f"time_step_s ({self.time_step_s}) must not exceed end_time_s ({self.end_time_s})")
        if self.solver not in SOLVERS:
            raise HbexuInputError(f"solver must be one of {list(SOLVERS)}, got {self.solver!r}")

    @property
    def explicit(self) -> bool:
        """Whether the solver is explicit (Exudyn's explicit main solver; no algebraic equations)."""
        return self.solver in EXPLICIT_SOLVERS

    @property
    def steps(self) -> int:
        """Number of time steps."""
        return int(round(self.end_time_s / self.time_step_s))

    @property
    def steps_per_sample(self) -> int:
        """Time steps between two sensor samples (at least one)."""
        return max(1, int(round(1.0 / (self.sample_rate_hz * self.time_step_s))))

    def sample_step_at_or_after(self, time_s: float) -> int:
        """The step index of the first sensor sample at or after ``time_s``."""
        sample = self.steps_per_sample
        return min(self.steps, sample * max(1, int(np.ceil(time_s / (self.time_step_s * sample) - 1e-9))))

    def as_dict(self) -> dict[str, Any]:
        """Plain values, for result metadata."""
        return asdict(self)


@dataclass(frozen=True)
class RunInfo:
    """What a solver run took: wall time, s; steps taken; simulated time reached, s; and of the wall time,
    what the Python functions between the step chunks took, s (``between`` and ``step_divisor``)."""

    wall_time_s: float
    steps: int
    end_time_s: float
    between_time_s: float = 0.0

    @property
    def steps_per_second(self) -> float:
        """Time steps per second of wall time."""
        return self.steps / self.wall_time_s if self.wall_time_s > 0 else float("inf")


def exudyn_settings(settings: SolverSettings, constant_mass_matrix: bool = False) -> Any:
    """Exudyn ``SimulationSettings`` for the given solver settings (no files written). With
    ``constant_mass_matrix`` (a system whose mass matrix does not change, such as the penalty formulation's:
    :attr:`hbexu.assembly.formulation.Formulation.constant_mass_matrix`) the solver computes and inverts it once,
    not at every step."""
    import exudyn as exu

    simulation = exu.SimulationSettings()
    simulation.timeIntegration.endTime = settings.end_time_s
    simulation.timeIntegration.numberOfSteps = settings.steps
    simulation.timeIntegration.generalizedAlpha.spectralRadius = settings.spectral_radius
    simulation.timeIntegration.newton.relativeTolerance = settings.newton_relative_tolerance
    simulation.timeIntegration.verboseMode = 0
    simulation.solution.file.write = False
    # on the step grid, so that samples stay uniform (also through chunks with finer steps)
    simulation.solution.sensors.writePeriod = settings.steps_per_sample * settings.time_step_s
    simulation.show.computationTime = False
    simulation.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    # explicit: the mass matrix is block diagonal per body (no constraints), inverted body by body
    simulation.timeIntegration.explicit.computeMassMatrixInversePerBody = True
    simulation.timeIntegration.reuseConstantMassMatrix = bool(constant_mass_matrix)
    # penalty contacts switch at step granularity: Exudyn's discontinuous iteration would otherwise redo
    # every step in which a contact opens or closes and shrink the step towards each event
    simulation.timeIntegration.discontinuous.iterationTolerance = 1e30
    simulation.timeIntegration.discontinuous.maxIterations = 1
    return simulation


def exudyn_solver_type(settings: SolverSettings) -> Any:
    """Exudyn's dynamic solver type for the settings."""
    import exudyn as exu

    return {"rk44": exu.DynamicSolverType.RK44, "velocity_verlet": exu.DynamicSolverType.VelocityVerlet,
            "generalized_alpha": exu.DynamicSolverType.GeneralizedAlpha}[settings.solver]


def run(mbs: Any, settings: SolverSettings, simulation_settings: Any | None = None,
        between: Callable[[Any, float], bool] | None = None, period_s: float | None = None,
        events_s: Sequence[float] = (), step_divisor: Callable[[], int] | None = None,
        done: Callable[[], bool] | None = None, constant_mass_matrix: bool = False) -> RunInfo:
    """Assemble (if needed) and solve ``mbs`` dynamically.

    With ``between``, the solver stops every ``period_s`` (and at each time of ``events_s``; both are
    rounded to the sample grid, so samples stay uniform) and calls ``between(mbs, t)``; a False return
    stops the run there (the solution so far is kept). This replaces a Python function called after
    every step: the steps in between run in Exudyn alone. ``step_divisor()``, asked before each chunk,
    divides the time step for that chunk (for example while a stiff contact is closed). After a stop by
    ``between``, ``done()`` tells a run that is complete (its end event came: the body at rest) from one
    that was stopped. ``constant_mass_matrix``: see :func:`exudyn_settings` (used without ``simulation_settings``).

    Raises :class:`SolverFailure` with the time reached when the solver stops early; the sensor data
    stored up to that time stay available in ``mbs``.
    """
    import exudyn as exu

    if not mbs.systemIsConsistent:
        mbs.Assemble()
    simulation = simulation_settings or exudyn_settings(settings, constant_mass_matrix)
    # Exudyn prints "VelocityVerlet: still under development" on every solve (the tests compare the solver
    # with RK44); its failures still raise, with their message
    quiet = settings.solver == "velocity_verlet"
    if quiet:
        exu.config.printToConsole = False
    start = time.perf_counter()
    stopped = False
    try:
        between_time = 0.0
        if between is None:
            success = mbs.SolveDynamic(simulation, solverType=exudyn_solver_type(settings))
        else:
            success, stopped, steps, between_time = _run_in_chunks(mbs, settings, simulation, between, period_s,
                                                                   events_s, step_divisor)
        detail = ""
    except Exception as error:  # Exudyn raises a plain RuntimeError/ValueError on solver failure
        success, detail = False, str(error)
    finally:
        if quiet:
            exu.config.printToConsole = True
    wall = time.perf_counter() - start
    reached = float(mbs.systemData.GetTime())
    if not success or (not stopped and reached < settings.end_time_s - 0.5 * settings.time_step_s):
        raise SolverFailure(
            f"solver stopped at t = {reached:.6g} s of {settings.end_time_s:.6g} s "
            f"(time step {settings.time_step_s:g} s): {detail or 'Newton did not converge'}",
            time_s=reached, detail=detail)
    if stopped and not (done and done()):
        raise SolverFailure(f"stopped at t = {reached:.6g} s of {settings.end_time_s:.6g} s", time_s=reached,
                            detail="stopped")
    return RunInfo(wall_time_s=wall, steps=steps if between is not None else settings.steps, end_time_s=reached,
                   between_time_s=between_time)


def _run_in_chunks(mbs: Any, settings: SolverSettings, simulation: Any, between: Callable[[Any, float], bool],
                   period_s: float | None, events_s: Sequence[float],
                   step_divisor: Callable[[], int] | None) -> tuple[bool, bool, int, float]:
    """Solve chunk by chunk; returns (success, stopped by ``between``, steps taken, wall time of ``between``
    and ``step_divisor``, s)."""
    import exudyn as exu

    h = settings.time_step_s
    steps = settings.steps
    # stops lie on the sensor grid: Exudyn writes the sensors at the end of every chunk, and the next
    # regular write is set back onto the grid below
    sample = settings.steps_per_sample
    every = sample * max(1, int(round((period_s or settings.end_time_s) / (h * sample))))
    stops = set(range(every, steps, every)) | {settings.sample_step_at_or_after(t) for t in events_s
                                               if t < settings.end_time_s}
    stops.add(steps)
    simulation.timeIntegration.solverType = exudyn_solver_type(settings)
    initial = _initial_accelerations(mbs, simulation) if settings.explicit else None
    solver = exu.MainSolverExplicit() if settings.explicit else exu.MainSolverImplicitSecondOrder()
    mbs.sys["dynamicSolver"] = solver
    if not solver.InitializeSolver(mbs, simulation):
        return False, False, 0, 0.0
    if initial is not None and not np.any(mbs.systemData.GetODE2Coordinates_tt()):
        # RK44 starts without accelerations: the sensors' t = 0 row would read zero accelerations
        mbs.systemData.SetODE2Coordinates_tt(initial, exu.ConfigurationType.Current)
    success, stopped, taken, previous, outside = True, False, 0, 0, 0.0
    write_initial = simulation.solution.file.writeInitialValues
    try:
        for index in sorted(stops):
            started = time.perf_counter()
            divisor = max(1, int(step_divisor())) if step_divisor else 1
            outside += time.perf_counter() - started
            solver.it.maxStepSize = h / divisor
            solver.it.endTime = index * h
            taken += (index - previous) * divisor
            previous = index
            if not solver.SolveSteps(mbs, simulation):
                success = False
                break
            solver.output.lastSensorsWritten = (index + sample) * h
            # each SolveSteps starts by writing its initial state: once is enough
            simulation.solution.file.writeInitialValues = False
            started = time.perf_counter()
            go_on = between(mbs, float(mbs.systemData.GetTime()))
            outside += time.perf_counter() - started
            if not go_on:
                stopped = True
                break
    finally:
        simulation.solution.file.writeInitialValues = write_initial
        solver.FinalizeSolver(mbs, simulation)
    return success, stopped, taken, outside


def _initial_accelerations(mbs: Any, simulation: Any) -> np.ndarray:
    """The accelerations of the initial state, M^-1 f (a system without constraints), from a solver of its own:
    evaluating them on the solver that then runs would leave its mass matrix in a state it does not expect."""
    import exudyn as exu

    probe = exu.MainSolverExplicit()
    probe.InitializeSolver(mbs, simulation)
    try:
        probe.ComputeMassMatrix(mbs)
        probe.ComputeODE2RHS(mbs)
        return np.linalg.solve(probe.GetSystemMassMatrix(), probe.GetSystemResidual())
    finally:
        probe.FinalizeSolver(mbs, simulation)


def release_system(mbs: Any) -> None:
    """Delete every item of ``mbs`` (Exudyn's ``Reset``) once its results have been read out.

    Python objects that a system holds (post-step functions, symbolic user functions) and that refer back
    to it make reference cycles through C++, which Python's garbage collector cannot break: the system and
    its stored sensor data would stay in memory after the last reference to it is dropped. Read every
    sensor (copies) before calling this; ``mbs`` is empty afterwards.
    """
    mbs.Reset()
