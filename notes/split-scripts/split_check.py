"""Every top-level definition of the old module equals one in the new package, verbatim
(with its attribute docstring):

    python notes/split-scripts/split_check.py OLD.py NEW_PACKAGE_DIR
"""
import ast, sys, glob
def defs(path):
    src = open(path).read(); tree = ast.parse(src); out = {}
    body = tree.body
    for i, node in enumerate(body):
        name = None
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)): name = node.name
        elif isinstance(node, ast.Assign) and isinstance(node.targets[0], ast.Name): name = node.targets[0].id
        elif isinstance(node, ast.AnnAssign): name = node.target.id
        if name is None or name == "__all__": continue
        seg = ast.get_source_segment(src, node, padded=True)
        if node_decos := getattr(node, "decorator_list", None):
            seg = "".join(src.splitlines(keepends=True)[node_decos[0].lineno - 1:node.end_lineno])
        if i + 1 < len(body) and isinstance(body[i+1], ast.Expr) and isinstance(getattr(body[i+1], "value", None), ast.Constant):
            seg += "\n" + ast.get_source_segment(src, body[i+1])
        out[name] = seg
    return out
old = defs(sys.argv[1]); new = {}
for p in glob.glob(sys.argv[2] + "/*.py"):
    for k, v in defs(p).items():
        assert k not in new, k; new[k] = v
same = sum(old[k] == new.get(k) for k in old)
print(f"{same} of {len(old)} definitions verbatim; missing {[k for k in old if k not in new]}; differ {[k for k in old if k in new and old[k] != new[k]]}; extra {[k for k in new if k not in old]}")
