"""A proof's explanation in the graph's words, read from its unsat core."""

from __future__ import annotations

from collections.abc import Sequence

from arbitration.behavior import Behavior
from arbitration.conditions import TRUE
from verification.session import Session

__all__ = [
    "because",
]


def because(session: Session, commands: Sequence[str], domain_core: Sequence[str]) -> str:
    """Why a proof holds, from its unsat core: the behaviors whose success it needs and the domain facts.

    A behavior whose invocation is valid under the domain is said to be always invocable, the shape of
    most proofs of no undefined state (a fallback that always applies and is assumed to succeed).
    """
    parts = []
    if len(commands) > 5:
        parts.append(f"the commands of {', '.join(commands)} are assumed to succeed")
        commands = ()
    for name in commands:
        option = session.tick.options[name]
        assert isinstance(option, Behavior)
        success = "its command is assumed to succeed"
        if option.precondition is not TRUE:
            success += f" wherever its precondition {option.precondition} holds"
        always = session.ask(session.logic.neg(session.tick.invocation[name])) == "unsat"
        invocable = "is always invocable" if always else f"is invocable where {option.invocation}"
        parts.append(f"{name!r} {invocable} and {success}")
    if domain_core:
        parts.append("the domain gives " + "; ".join(domain_core))
    if not parts:
        return "holds by the graph's structure alone (no command success or domain fact needed)"
    return "holds because " + ", and ".join(parts)
