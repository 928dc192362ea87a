"""Force-element families; each module holds one family evaluated by one kernel."""

from .applied import Applied
from .bilinear_damper import BilinearDamper
from .bump_stop import BumpStop
from .bushing import Bushing, trailing_arm_matrix
from .spring_damper import SpringDamper
from .tyre import Tyre
from .user import UserForce

FAMILIES = {cls.family: cls for cls in (SpringDamper, Bushing, BumpStop, BilinearDamper,
                                        Applied, UserForce, Tyre)}

__all__ = ["FAMILIES", "trailing_arm_matrix"]
