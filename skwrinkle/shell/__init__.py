r"""The local model's field: a moderate-rotation (von Kármán type) shell on a flat
reference, with DKT bending.

One vector ``x`` holds the in-plane displacement (P1 or P2) and the deflection with
its vertex slopes, measured from the stress-free initial shape :math:`w_0`; ``x = 0``
is the unloaded, stress-free state. The modules, in reading order:

1. :mod:`~skwrinkle.shell.forms`: the kinematics and energies as readable scikit-fem
   forms (``shell_residual``, ``shell_tangent``, the geometric stiffness, the energies),
   and the composite element.
2. :mod:`~skwrinkle.shell.dofs`: where each unknown sits (``ShellDofs``).
3. :mod:`~skwrinkle.shell.kernel`: the same forms vectorised over all elements for the
   Newton loop (``ShellKernel``, ``ShellFields``); the tests check both agree.
4. :mod:`~skwrinkle.shell.model`: ``ShellModel``, the object a user holds, and
   ``shell_model``; its methods are an index of the modules below.
5. :mod:`~skwrinkle.shell.loads`: pressure, edge and point loads.
6. :mod:`~skwrinkle.shell.boundary_conditions`: conditions by boundary name (fixed
   dofs, or :class:`Supports` with the slopes of slanted and curved simply supported
   edges in a rotated frame), the rigid-body check of the supports;
   :mod:`~skwrinkle.shell.simple_support`: the tangential slope of simple support on
   any polygonal boundary, and where a polygon has corners.
7. :mod:`~skwrinkle.shell.mass`: the lumped mass and the deflection's gradient form of
   the stabilisation's damping.
8. :mod:`~skwrinkle.shell.buckling`: linear buckling under a membrane force state.

The second family, MITC4 on quadrilaterals (``shell_model(..., shell='mitc4')``), has
the same dof layout and model interface: :mod:`~skwrinkle.shell.mitc4_forms` (its forms),
:mod:`~skwrinkle.shell.mitc4_kernel` (its kernel), :mod:`~skwrinkle.shell.mitc4`
(:class:`MITC4Model`); loads, supports, mass and buckling above serve both.

Tied dofs (:func:`tie`, x = T y) live with the other changes of unknowns in
:mod:`skwrinkle.supports`.
"""
from ..materials import voigt_to_tensor as voigt_stress_to_tensor
from ..supports import Tied, tie
from .boundary_conditions import (SUPPORTS, Supports, SupportError, check_supports,
                                  rigid_body_modes)
from .buckling import SIGNS, BucklingModes, linear_buckling, uniform_stress
from .dofs import PRESCRIBABLE, ShellDofs
from .forms import (DEFAULT_INTORDER, IN_PLANE, bending_energy_form, geometric_stiffness_form,
                    isotropic, membrane_energy_form, shell_basis, shell_element, shell_residual,
                    shell_tangent, sym, voigt)
from .kernel import CHUNK, ShellFields, ShellKernel
from .mitc4 import MITC4Model, mitc4_model
from .mitc4_forms import SHEAR, SHEAR_CORRECTION, mitc4_basis, mitc4_element
from .mitc4_kernel import MITC4Fields, MITC4Kernel
from .model import MESH_ELEMENT, SHELLS, ShellModel, check_shell, shell_model
from .simple_support import SMOOTH_TURN

__all__ = ["BucklingModes", "CHUNK", "DEFAULT_INTORDER", "IN_PLANE", "PRESCRIBABLE", "SIGNS",
           "MESH_ELEMENT", "MITC4Fields", "MITC4Kernel", "MITC4Model", "SHEAR", "SHEAR_CORRECTION", "SHELLS",
           "check_shell", "mitc4_basis", "mitc4_element", "mitc4_model",
           "SMOOTH_TURN", "SUPPORTS", "ShellDofs", "ShellFields", "ShellKernel", "ShellModel",
           "SupportError", "Supports", "Tied",
           "bending_energy_form", "check_supports", "geometric_stiffness_form", "isotropic",
           "linear_buckling", "membrane_energy_form", "rigid_body_modes", "shell_basis",
           "shell_element", "shell_model", "shell_residual", "shell_tangent", "sym", "tie",
           "uniform_stress", "voigt", "voigt_stress_to_tensor"]
