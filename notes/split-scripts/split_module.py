"""Split a module into a package of the same name, every top-level definition moved
verbatim (with the attribute docstring that follows a constant), as session 14 did for
seven modules and session 15 for ``radar/calibration.py`` (``*_map.json`` and
``*_headers/`` beside this file):

    python notes/split-scripts/split_module.py OLD.py NEW_PACKAGE_DIR HEADERS_DIR MAP.json
    ruff check --fix --select F401,I NEW_PACKAGE_DIR
    python notes/split-scripts/split_check.py OLD.py NEW_PACKAGE_DIR

OLD.py is the module as it was (``git show 8f86f3c:src/metamoran/sim/objects.py``; the
other six likewise; ``git show 1e65b9d:src/metamoran/radar/calibration.py``). MAP.json maps each new module to the names it holds; HEADERS_DIR holds ``<module>.txt``
(its docstring) and ``__init__.txt``. Each module gets the old import block (relative
imports one level deeper, only the names it uses) and imports of the names it uses from
its siblings; ``__init__`` re-exports the old ``__all__`` (other importers name the new
module). Lazy relative imports inside function bodies are not rewritten: each needs one
more dot by hand, and ``split_check.py`` then lists its function as the one difference.
"""
import ast
import json
import os
import sys

OLD, PKG, HEADERS_DIR, MAP = sys.argv[1:5]  # old module, new package dir, headers, map
src = open(OLD).read()
lines = src.splitlines(keepends=True)
tree = ast.parse(src)
MODULES = json.load(open(MAP))

imports, blocks, order, span = [], {}, [], {}
body = tree.body[1:]
i = 0
while i < len(body):
    node = body[i]
    if isinstance(node, (ast.Import, ast.ImportFrom)):
        imports.append(node); i += 1; continue
    if isinstance(node, ast.Assign) and node.targets[0].id == "__all__":
        all_node = node; i += 1; continue
    if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
        name = node.name
    elif isinstance(node, (ast.Assign, ast.AnnAssign)):
        name = (node.targets[0] if isinstance(node, ast.Assign) else node.target).id
    else:
        raise SystemExit(f"unexpected node at {node.lineno}")
    start = node.decorator_list[0].lineno if getattr(node, "decorator_list", None) else node.lineno
    end = node.end_lineno
    if (i + 1 < len(body) and isinstance(body[i + 1], ast.Expr)
            and isinstance(body[i + 1].value, ast.Constant) and isinstance(body[i + 1].value.value, str)):
        end = body[i + 1].end_lineno; i += 1
    blocks[name] = "".join(lines[start - 1:end])
    span[name] = (start, end)
    order.append(name)
    i += 1
assigned = [n for names in MODULES.values() for n in names]
assert sorted(assigned) == sorted(order), (set(order) ^ set(assigned))
module_of = {n: m for m, names in MODULES.items() for n in names}

def import_src_for(used):
    out = ""
    for n in imports:
        if isinstance(n, ast.ImportFrom):
            if n.module == "__future__":
                continue
            keep = [a.name for a in n.names if (a.asname or a.name) in used]
            if keep:
                level = n.level + 1 if n.level else 0  # one package deeper
                out += f"from {'.' * level}{n.module or ''} import " + ", ".join(keep) + "\n"
        else:
            for a in n.names:
                if (a.asname or a.name).split(".")[0] in used:
                    out += f"import {a.name}" + (f" as {a.asname}\n" if a.asname else "\n")
    return out

def used_names(code):
    tree = ast.parse(code)
    return ({n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
            | {n.value.id for n in ast.walk(tree) if isinstance(n, ast.Attribute) and isinstance(n.value, ast.Name)})

os.makedirs(PKG, exist_ok=True)
for module, names in MODULES.items():
    code = ""
    for k, n in enumerate(names):
        if k:
            prev = names[k - 1]
            adjacent = order.index(n) == order.index(prev) + 1
            gap = "".join(lines[span[prev][1]:span[n][0] - 1]) if adjacent else "\n\n"
            if adjacent and "# ---" in gap:
                gap = "\n\n"
            code += gap
        code += blocks[n]
    used = set().union(*(used_names(blocks[n]) for n in names))
    own = {}
    for n in sorted(used):
        m = module_of.get(n)
        if m and m != module:
            own.setdefault(m, []).append(n)
    own_src = "".join(f"from .{m} import {', '.join(sorted(v))}\n" for m, v in sorted(own.items()))
    header = open(os.path.join(HEADERS_DIR, module + ".txt")).read().rstrip("\n")
    text = (f'"""{header}\n"""\n\nfrom __future__ import annotations\n\n'
            f'{import_src_for(used)}{own_src}\n\n' + code)
    open(os.path.join(PKG, module + ".py"), "w").write(text)
# __init__
public = ast.literal_eval(all_node.value)
init_header = open(os.path.join(HEADERS_DIR, "__init__.txt")).read().rstrip("\n")
init = f'"""{init_header}\n"""\n\nfrom __future__ import annotations\n\n'
for module, names in MODULES.items():
    pub = [n for n in public if module_of.get(n) == module]
    if pub:
        init += f"from .{module} import {', '.join(pub)}\n"
for n in imports:  # names of __all__ the old module imported: re-exported from their origin
    if isinstance(n, ast.ImportFrom) and n.module != "__future__":
        keep = [a.name for a in n.names if (a.asname or a.name) in public]
        if keep:
            level = n.level + 1 if n.level else 0
            init += f"from {'.' * level}{n.module or ''} import " + ", ".join(keep) + "\n"
init += "\n__all__ = [\n" + "".join(f'    "{n}",\n' for n in public) + "]\n"
open(os.path.join(PKG, "__init__.py"), "w").write(init)
print("blocks", len(blocks))
