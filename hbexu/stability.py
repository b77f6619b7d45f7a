"""The damping an explicit step can carry, shared by the contacts and the joint stops.

An explicit step h damps a body of mass m (or moment of inertia I) with a viscous coefficient c stably while
c h / m < 2 (c h / I for a rotation). hbexu keeps c h / m <= :data:`DAMPING_STEP_PRODUCT` at the default step
:data:`REFERENCE_STEP_S` (a margin of two), for the contacts' impact damping (:mod:`hbexu.contact.pairs`) and
for the joint stops (:func:`hbexu.subject.stable_stop_damping`). The reference step, not the step a run uses,
sets the bound: halving the step must not change the model.
"""

REFERENCE_STEP_S = 1.0e-4
DAMPING_STEP_PRODUCT = 1.0


def largest_stable_damping(mass_or_inertia: float) -> float:
    """The largest viscous coefficient a body of this mass (kg) or moment of inertia (kg m^2) may carry,
    N s/m or N m s/rad."""
    return DAMPING_STEP_PRODUCT * mass_or_inertia / REFERENCE_STEP_S
