"""Every public name of the modules before the 0.2 layout still imports from its old module.

The lists were read off the sources at 79d1586 (top-level functions, classes and constants
without a leading underscore); a move that forgets a re-export fails here."""
import importlib

import pytest

OLD_PUBLIC_NAMES = {
    'skwrinkle.assembly': (
        'Scatter', 'basis_gradients', 'Coupled'
    ),
    'skwrinkle.boundaries': (
        'LBCS', 'TRANSFERS', 'LocalRegion', 'region_from_wrinkles', 'corner_patch',
        'region_from_polygon', 'LocalBoundary', 'local_boundary', 'w_supports',
        'boundary_displacements'
    ),
    'skwrinkle.cli': (
        'run_global', 'write_shell_figures', 'run_local', 'run_conventional',
        'figure_scripts', 'run_reproduce', 'main'
    ),
    'skwrinkle.elements': (
        'EDGES', 'DOFNAMES', 'quadratic_shape_functions', 'dkt_nodal_map', 'ElementTriDKT',
        'bernstein_coefficients', 'bernstein_polynomials', 'deflection_basis',
        'vertex_dofs', 'find_elements', 'deflection_at', 'deflection_refined'
    ),
    'skwrinkle.globallocal': (
        'EDGE_BAND', 'LocalOptions', 'ShellParts', 'shell_with_lines', 'LocalModel',
        'local_model', 'with_gamma_displacements', 'ShellResult', 'solve_shell',
        'solve_local', 'ConventionalModel', 'conventional_model',
        'solve_conventional', 'GlobalLocalResult', 'global_local'
    ),
    'skwrinkle.imperfections': (
        'DISTRIBUTIONS', 'faceted_slopes', 'interior_vertices', 'random_imperfection',
        'eigenmode_imperfection', 'plot_imperfection'
    ),
    'skwrinkle.io': (
        'atomic_write', 'provenance', 'save_json', 'load_script', 'element_means',
        'membrane_cell_data', 'write_vtu', 'write_membrane_vtu'
    ),
    'skwrinkle.lines': (
        'GEOMETRY_TOLERANCE', 'CircularSection', 'STEEL_PIN', 'KEVLAR_CABLE', 'CABLE_LENGTH',
        'extra_dofs', 'BoundaryChain', 'boundary_chain', 'LineNodes',
        'membrane_line_nodes', 'midpoint_node', 'cable_points', 'tip_load', 'Beam2D',
        'Beam3D', 'Rod'
    ),
    'skwrinkle.materials': (
        'TAUT', 'WRINKLED', 'SLACK', 'STATE_NAMES', 'check_range', 'Elastic', 'Wrinkling',
        'plane_stress', 'principal', 'strain_rotation', 'MaterialResponse',
        'elastic_response', 'wrinkle_state'
    ),
    'skwrinkle.membrane': (
        'ELEMENTS', 'INTORDER', 'ELEMENT_TAUT', 'ELEMENT_PARTLY_WRINKLED', 'ELEMENT_WRINKLED',
        'ELEMENT_SLACK', 'ELEMENT_CLASS_NAMES', 'membrane_basis', 'green_strain',
        'voigt_to_tensor', 'respond', 'membrane_fields', 'membrane_residual',
        'membrane_tangent', 'MembraneResult', 'element_classes', 'MembraneModel',
        'membrane_model', 'COMPONENTS', 'boundary_dofs', 'edge_load'
    ),
    'skwrinkle.meshes': (
        'SIDE', 'CUT_EDGE', 'CELLS_PER_SIDE', 'DEFAULT_PATCH_SIZE', 'CORNERS',
        'ELEMENT_TYPES', 'OUTER_BOUNDARIES', 'GLOBAL_DENSITIES', 'LOCAL_DENSITIES',
        'PAPER_GLOBAL_ELEMENTS', 'PAPER_GLOBAL_BEAMS', 'PAPER_LOCAL_ELEMENTS',
        'PAPER_LOCAL_BEAMS', 'BoundaryTests', 'CutEdge', 'cut_edge_geometry',
        'outer_boundary_tests', 'cut_square_mesh', 'triangulated',
        'facets_of_node_pairs', 'subdivided', 'global_mesh', 'local_density',
        'corner_region_elements', 'points_in_polygon', 'local_mesh',
        'paper_local_mesh', 'cut_edge_nodes', 'pin_midpoint_node', 'element_angles',
        'element_areas', 'edge_aspect_ratios', 'save_mesh', 'load_mesh', 'mesh_table',
        'mesh_table_markdown', 'mesh_table_json'
    ),
    'skwrinkle.plotting': (
        'CLASS_COLOURS', 'element_polygons', 'element_field', 'wrinkle_map',
        'principal_stress_map', 'tension_rays', 'save_figure', 'local_boundaries',
        'deflection_contour', 'profile'
    ),
    'skwrinkle.postprocess': (
        'Line', 'WrinkleMetrics', 'lobes', 'wrinkle_metrics', 'wrinkled_area',
        'excess_strain', 'distance_to_facets', 'interior_height'
    ),
    'skwrinkle.problems.annulus': (
        'LameAnnulus', 'wrinkled_radius'
    ),
    'skwrinkle.problems.corner': (
        'T2_CORNERS', 'MEMBRANE_ELEMENT', 'CornerMembrane', 'Corner', 'GlobalModel',
        'global_model', 'GlobalResult', 'quadrant_of', 'wrinkled_area_by_corner',
        'solve_global'
    ),
    'skwrinkle.shell': (
        'IN_PLANE', 'DEFAULT_INTORDER', 'SUPPORTS', 'PRESCRIBABLE', 'CHUNK', 'shell_element',
        'shell_basis', 'isotropic', 'sym', 'voigt', 'voigt_stress_to_tensor',
        'shell_residual', 'shell_tangent', 'geometric_stiffness_form',
        'membrane_energy_form', 'bending_energy_form', 'ShellDofs', 'ShellFields',
        'ShellModel', 'shell_model', 'uniform_stress', 'rigid_body_modes',
        'SupportError', 'check_supports', 'BucklingModes', 'linear_buckling', 'Tied',
        'tie'
    ),
    'skwrinkle.solvers': (
        'LINEAR_SOLVER_NAMES', 'CHECKPOINT_FORMAT', 'DENSE_EIGENVALUE_LIMIT',
        'DENSE_INERTIA_LIMIT', 'available_linear_solvers', 'SolverStats',
        'Factorization', 'LinearSolver', 'linear_solver', 'System', 'lumped_mass',
        'NonConvergenceError', 'NewtonResult', 'newton', 'trust_region_newton',
        'Stability', 'UnstableEquilibriumWarning', 'stability',
        'least_stable_damping', 'TRUST_REGION_USES', 'Stabilisation', 'Increment',
        'TABLE_HEADER', 'Path', 'print_progress', 'load_stepping', 'read_checkpoint'
    ),
    'skwrinkle.studies': (
        'DEFAULT_CACHE', 'Case', 'CaseResult', 'run_case', 'run_study', 'mesh_convergence',
        'boundary_condition_study', 'thickness_study', 'load_level_study',
        'plot_profiles', 'plot_convergence'
    ),
    'skwrinkle.supports': (
        'rotation_matrix', 'in_rotated_frame'
    ),
}


@pytest.mark.parametrize("module", sorted(OLD_PUBLIC_NAMES))
def test_old_public_names_import(module):
    mod = importlib.import_module(module)
    missing = [name for name in OLD_PUBLIC_NAMES[module] if not hasattr(mod, name)]
    assert not missing, f"{module} lost {missing}"

