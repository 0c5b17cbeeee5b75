"""The arbitration core: behavior blocks, arbitrators and conditions as data.

Everything a graph author needs is importable from here; nothing here imports Z3 or the rest of the
project, so :mod:`verification` can prove any graph built with it.
"""

from arbitration.arbitrator import Arbitrator, iter_options
from arbitration.behavior import Behavior, CommandBudgetExceeded
from arbitration.conditions import (
    FALSE,
    TRUE,
    Condition,
    Constant,
    Explanation,
    Term,
    Variable,
    all_of,
    any_of,
    boolean,
    enum,
    integer,
    real,
)
from arbitration.cost import Candidate, CostArbitrator, per_option
from arbitration.domain import Domain
from arbitration.errors import (
    ArbitrationError,
    CycleError,
    DuplicateNameError,
    ExpressionError,
    GraphError,
    MissingVariableError,
    PlacedTwiceError,
    SituationError,
    UndeclaredVariableError,
    UndefinedStateError,
    VariableTypeError,
)
from arbitration.export import to_dot, to_mermaid
from arbitration.graph import validate
from arbitration.option import Option, Placement
from arbitration.priority import PriorityArbitrator
from arbitration.random_arbitrator import RandomArbitrator
from arbitration.sequence import SequenceArbitrator
from arbitration.situation import Situation
from arbitration.trace import Decision, Trace, TraceNode

__all__ = [
    "FALSE",
    "TRUE",
    "ArbitrationError",
    "Arbitrator",
    "Behavior",
    "Candidate",
    "CommandBudgetExceeded",
    "Condition",
    "Constant",
    "CostArbitrator",
    "CycleError",
    "Decision",
    "Domain",
    "DuplicateNameError",
    "Explanation",
    "ExpressionError",
    "GraphError",
    "MissingVariableError",
    "Option",
    "PlacedTwiceError",
    "Placement",
    "PriorityArbitrator",
    "RandomArbitrator",
    "SequenceArbitrator",
    "Situation",
    "SituationError",
    "Term",
    "Trace",
    "TraceNode",
    "UndeclaredVariableError",
    "UndefinedStateError",
    "Variable",
    "VariableTypeError",
    "all_of",
    "any_of",
    "boolean",
    "enum",
    "integer",
    "iter_options",
    "per_option",
    "real",
    "to_dot",
    "to_mermaid",
    "validate",
]
