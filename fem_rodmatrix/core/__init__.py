"""The coupled-model core: prepare -> condense -> solve -> result for any discretisation.

:mod:`.discretisation` says what a model supplies (blocks at eta = 1, the beam, the outer-surface
operator, a field writer); :mod:`.prepared` owns the condensation, the solve envelope
(:mod:`.envelope`) and the result. No dolfinx at import time (the discretisations bring it).
"""

from .discretisation import Blocks, Discretisation, OuterForms
from .envelope import initial_pair_count
from .prepared import PreparedModel, Solution

__all__ = ["Blocks", "Discretisation", "OuterForms", "PreparedModel", "Solution", "initial_pair_count"]
