"""How the documentation resolves its Python cross-references: a reference by a public
alias or by a name the module imports resolves to where the object is defined; any other miss stays a miss (and fails a -W
build, ``nitpicky`` in conf.py)."""
from __future__ import annotations

import importlib
import inspect


def _python_object(path: str):
    """The object a dotted path names, importing its modules, or None."""
    parts = path.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except Exception:
            continue
        try:
            for name in parts[cut:]:
                obj = getattr(obj, name)
        except AttributeError:
            return None
        return obj
    return None


def _canonical(path: str) -> str | None:
    """Where the object ``path`` names is documented: its defining module and qualified
    name (an attribute: that of its owner, plus its name)."""
    parts = path.split(".")
    for cut in range(len(parts), 0, -1):
        obj = _python_object(".".join(parts[:cut]))
        if obj is None:
            continue
        if inspect.ismodule(obj):
            where = obj.__name__
        elif getattr(obj, "__qualname__", None) and getattr(obj, "__module__", None):
            where = f"{obj.__module__}.{obj.__qualname__}"
        else:
            continue
        return ".".join([where, *parts[cut:]])
    return None


def _documented(env, name: str) -> str | None:
    """The one documented Python object whose last name is ``name``, if only one is."""
    objects = env.get_domain("py").objects
    found = [full for full in objects if full.rsplit(".", 1)[-1] == name]
    return found[0] if len(found) == 1 else None


def resolve_where_defined(app, env, node, contnode):
    """A Python reference by a public alias (``skwrinkle.solvers.System``) or by a name the
    docstring's module imports (``System``) resolves to where the object is defined and
    documented; any other missing reference stays missing (and fails a -W build)."""
    if node.get("refdomain") != "py" or not node.get("reftarget"):
        return None
    target = node["reftarget"].lstrip("~.")
    here = [node.get("py:module"), ".".join(filter(None, [node.get("py:module"),
                                                          node.get("py:class")]))]
    domain = env.get_domain("py")
    for candidate in [f"{scope}.{target}" for scope in here if scope] + [target]:
        canonical = _canonical(candidate)
        if canonical and canonical != node["reftarget"]:
            found = domain.resolve_xref(env, node["refdoc"], app.builder, "obj", canonical,
                                        node, contnode)
            if found is not None:
                return found
    if "." not in target and (unique := _documented(env, target)):
        # a short name in an annotation the module imports only for type checking
        return domain.resolve_xref(env, node["refdoc"], app.builder, "obj", unique, node,
                                   contnode)
    return None
