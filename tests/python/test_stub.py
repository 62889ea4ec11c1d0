"""The type stub (python/sparsemorph/_sparsemorph.pyi) against the module it describes: every
class, function, method and property the module has is in the stub with the same parameter
names in the same order, and the stub names nothing the module lacks."""
import ast
import inspect
import pathlib
import re

import sparsemorph
from sparsemorph import _sparsemorph

STUB = pathlib.Path(_sparsemorph.__file__).with_name("_sparsemorph.pyi")


def stub_tree():
    """{name: params} for functions, {class: {member: params or 'property'}} for classes."""
    tree = ast.parse(STUB.read_text())
    functions, classes, values = {}, {}, set()

    def params(f):  # "*" where the keyword-only ones start
        names = [a.arg for a in f.args.args] + (["*"] if f.args.kwonlyargs else []) + [a.arg for a in f.args.kwonlyargs]
        return [n for n in names if n != "self"]

    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            functions[node.name] = params(node)
        elif isinstance(node, ast.ClassDef):
            members = {}
            for m in node.body:
                if isinstance(m, ast.FunctionDef):
                    is_property = any(isinstance(d, ast.Name) and d.id == "property" for d in m.decorator_list)
                    members[m.name] = "property" if is_property else params(m)
            classes[node.name] = members
        elif isinstance(node, ast.AnnAssign):
            values.add(node.target.id)
    return functions, classes, values


def native_params(f):
    """Parameter names from pybind11's signature line, `name(self: T, a: T = d, ...) -> R`."""
    line = (f.__doc__ or "").splitlines()[0]
    inside = line[line.index("(") + 1:line.rindex(")")]
    names = [part.strip() if part.strip() == "*" else re.match(r"\s*\*{0,2}(\w+)", part).group(1)
             for part in inside.split(",") if part.strip()]
    return [n for n in names if n != "self"]


def test_the_stub_names_what_the_module_has():
    assert STUB.is_file() and STUB.with_name("py.typed").is_file()
    functions, classes, values = stub_tree()
    public = {n for n in dir(_sparsemorph) if not n.startswith("_")} | {"__version__"}
    assert public == set(functions) | set(classes) | values, "the stub and the module name different things"
    for name, params in functions.items():
        assert native_params(getattr(_sparsemorph, name)) == params, name
    for cls_name, members in classes.items():
        cls = getattr(_sparsemorph, cls_name)
        native = {n for n, v in vars(cls).items() if not n.startswith("_") or n in ("__init__", "__enter__", "__exit__", "__bool__")}
        if not (cls.__init__.__doc__ or "").startswith("__init__("):
            native.discard("__init__")  # made by load(), not constructed: pybind11's placeholder
        assert native == set(members) - {"__repr__"}, (cls_name, native ^ set(members))
        for name, params in members.items():
            member = inspect.getattr_static(cls, name)
            if params == "property":
                assert isinstance(member, property), (cls_name, name)
            elif name not in ("__enter__", "__exit__", "__bool__"):
                assert native_params(getattr(cls, name)) == params, (cls_name, name)


def test_the_package_exports_the_native_names():
    functions, classes, _ = stub_tree()
    for name in list(functions) + list(classes):
        assert getattr(sparsemorph, name) is getattr(_sparsemorph, name)
