"""The type stubs (autosculpt.pyi) name what the module has, and no more."""
import ast
import pathlib

import autosculpt as a

STUB = pathlib.Path(__file__).resolve().parents[1] / "autosculpt.pyi"


def stub_names():
    tree = ast.parse(STUB.read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        if isinstance(node, ast.ClassDef):
            names = set()
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    names.add(item.name)
                elif isinstance(item, ast.AnnAssign):
                    names.add(item.target.id)
                elif isinstance(item, ast.Assign):
                    names.update(t.id for t in item.targets)
            for base in node.bases:  # members of stub-only helper bases
                if isinstance(base, ast.Name) and base.id in members:
                    names |= members[base.id]
            members[node.name] = names
        elif isinstance(node, ast.AnnAssign):
            top.add(node.target.id)
    return top, members


def test_every_module_name_is_in_the_stubs():
    top, members = stub_names()
    public = {n for n in dir(a) if not n.startswith("_")} | {"__version__"}
    assert public - top == set()
    for name in public:
        obj = getattr(a, name)
        if isinstance(obj, type) and name in members:
            own = {n for n in vars(obj) if not n.startswith("_")} - {"name", "value"}
            if hasattr(obj, "__members__"):
                own = (own - {n for n in dir(int)}) | set(obj.__members__)
            assert own - members[name] == set(), name


def test_the_stubs_name_nothing_the_module_lacks():
    top, members = stub_names()
    helpers = {"ArrayLike", "Float64Array", "Int32Array", "Operation", "_SampleArrays"}
    assert {n for n in top - helpers if not hasattr(a, n)} == set()
    for name, names in members.items():
        if name in helpers or name == "Error":  # Error's file, path, message are set on each instance
            continue
        obj = getattr(a, name)
        missing = {n for n in names if not n.startswith("__") and not hasattr(obj, n)}
        assert missing == set(), name
