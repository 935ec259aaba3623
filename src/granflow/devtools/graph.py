"""Import graph of a package, drawn from its source with :mod:`ast`, and a check of its layer order.

Every ``import`` and ``from ... import`` of the package's own modules is read, at module level and
inside functions (a deferred import is still a dependency; it only hides a cycle from the
interpreter), absolute or relative. Imports under ``if TYPE_CHECKING:`` are kept and labelled
``typing``.

The module graph is collapsed to *nodes*: the first component below the package
(``granflow._core.loop`` → ``_core``, ``granflow.engine`` → ``engine``; the package's own
``__init__`` is the node ``granflow``). :data:`LAYERS` orders the nodes from the bottom; an import
from a node to a node of a higher layer runs back up and is reported, as is every import cycle
between modules and between nodes.

Run ``python -m granflow.devtools.graph`` (text list, cycles, upward arrows; exit status 1 if any
cycle or upward arrow) or add ``--mermaid`` for a Mermaid flowchart of the nodes.
"""

from __future__ import annotations

import argparse
import ast
import sys
from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

#: The layers of granflow from the bottom: a node may import nodes of its own layer or below.
#: ``io`` sits below ``analysis`` (analyses read run folders through io), ``analysis`` beside
#: ``assembly`` (a start grown by shear measures its order with it), and nothing below
#: ``simulation`` imports it or ``cli``. The package facade ``granflow`` and ``devtools`` sit on top.
LAYERS: list[list[str]] = [
    ["_core", "_cache", "_version", "_lazy", "progress"],
    ["errors", "state", "box", "frame"],
    ["config"],
    ["theory", "builders", "engine", "io"],
    ["assembly", "analysis"],
    ["observers"],
    ["simulation"],
    ["report", "sweep", "reproduction", "masstransfer", "bench"],
    ["cli", "granflow", "__main__", "devtools"],
]


@dataclass(frozen=True)
class Edge:
    """One import statement of a package module naming another module of the package.

    Attributes
    ----------
    source, target : str
        Dotted module names (a package is named by its ``__init__``: ``granflow.analysis``).
    path : str
        File of the importing module, relative to the package's parent directory.
    line : int
        Line of the import statement.
    kind : str
        ``"module"`` (executed at import), ``"deferred"`` (inside a function or method) or
        ``"typing"`` (under ``if TYPE_CHECKING:``).
    """

    source: str
    target: str
    path: str
    line: int
    kind: str


@dataclass
class Graph:
    """The modules of a package and the imports between them.

    Attributes
    ----------
    package : str
        Top-level package name (``"granflow"``).
    modules : dict[str, Path]
        Dotted module name → source file.
    edges : list[Edge]
        Every import of one package module by another (several per pair if imported several times).
    """

    package: str
    modules: dict[str, Path] = field(default_factory=dict)
    edges: list[Edge] = field(default_factory=list)

    def node(self, module: str) -> str:
        """Collapse a dotted module name to its node: the first component below the package."""
        parts = module.split(".")
        return parts[1] if len(parts) > 1 else parts[0]

    def module_adjacency(self) -> dict[str, set[str]]:
        """Module → set of modules it imports (self-imports dropped)."""
        adj: dict[str, set[str]] = {m: set() for m in self.modules}
        for e in self.edges:
            if e.source != e.target:
                adj[e.source].add(e.target)
        return adj

    def node_adjacency(self) -> dict[str, set[str]]:
        """Node → set of nodes it imports (imports inside one node dropped)."""
        adj: dict[str, set[str]] = {self.node(m): set() for m in self.modules}
        for e in self.edges:
            a, b = self.node(e.source), self.node(e.target)
            if a != b:
                adj[a].add(b)
        return adj

    def node_edges(self) -> dict[tuple[str, str], list[Edge]]:
        """(importing node, imported node) → the import statements behind that arrow."""
        out: dict[tuple[str, str], list[Edge]] = defaultdict(list)
        for e in self.edges:
            a, b = self.node(e.source), self.node(e.target)
            if a != b:
                out[a, b].append(e)
        return dict(out)


def _module_name(package_dir: Path, package: str, path: Path) -> str:
    rel = path.relative_to(package_dir).with_suffix("")
    parts = [package, *rel.parts]
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(tree: ast.Module) -> Iterable[tuple[ast.Import | ast.ImportFrom, str]]:
    """Yield every import statement of a module with its kind (module, deferred or typing)."""

    def visit(node: ast.AST, kind: str) -> Iterable[tuple[ast.Import | ast.ImportFrom, str]]:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.Import | ast.ImportFrom):
                yield child, kind
            elif isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
                yield from visit(child, "deferred" if kind == "module" else kind)
            elif isinstance(child, ast.If) and _is_type_checking(child.test):
                for stmt in child.body:
                    yield from visit(ast.Module(body=[stmt], type_ignores=[]), "typing")
                for stmt in child.orelse:
                    yield from visit(ast.Module(body=[stmt], type_ignores=[]), kind)
            else:
                yield from visit(child, kind)

    yield from visit(tree, "module")


def _resolve(modules: dict[str, Path], name: str) -> str | None:
    """The longest prefix of a dotted name that is a module of the package, or None."""
    parts = name.split(".")
    while parts:
        candidate = ".".join(parts)
        if candidate in modules:
            return candidate
        parts.pop()
    return None


def build_graph(package_dir: Path | str, package: str | None = None) -> Graph:
    """Parse every module below ``package_dir`` and collect its imports of the package's modules.

    Parameters
    ----------
    package_dir : path
        Directory of the package (the one holding its ``__init__.py``).
    package : str, optional
        Its import name; the directory name by default.

    Returns
    -------
    Graph
        Modules and import edges. ``from pkg.a import b`` is an edge to ``pkg.a.b`` when that is a
        module and to ``pkg.a`` otherwise; a relative import is resolved against the importing
        module's package.
    """
    package_dir = Path(package_dir)
    package = package or package_dir.name
    graph = Graph(package)
    for path in sorted(package_dir.rglob("*.py")):
        graph.modules[_module_name(package_dir, package, path)] = path
    for module, path in graph.modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        is_package = path.name == "__init__.py"
        rel_path = str(path.relative_to(package_dir.parent))
        for stmt, kind in _imports(tree):
            targets: list[str] = []
            if isinstance(stmt, ast.Import):
                targets = [a.name for a in stmt.names]
            else:
                if stmt.level:
                    # `from . import x` in pkg/a/b.py is relative to pkg.a; in pkg/a/__init__.py too.
                    base = module.split(".") if is_package else module.split(".")[:-1]
                    base = base[: len(base) - (stmt.level - 1)]
                    stem = ".".join([*base, stmt.module] if stmt.module else base)
                else:
                    stem = stmt.module or ""
                targets = [f"{stem}.{a.name}" for a in stmt.names if a.name != "*"] or [stem]
                # `from pkg.a import name` where name is not a module imports pkg.a itself.
                targets = [t if t in graph.modules else stem for t in targets]
            for t in dict.fromkeys(targets):
                if t != package and not t.startswith(package + "."):
                    continue
                resolved = _resolve(graph.modules, t)
                if resolved is not None:
                    graph.edges.append(Edge(module, resolved, rel_path, stmt.lineno, kind))
    return graph


def strongly_connected(adj: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one member (Tarjan), each sorted, in name order."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    comps: list[list[str]] = []
    counter = 0

    def visit(v: str) -> None:
        nonlocal counter
        index[v] = low[v] = counter
        counter += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(adj.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(sorted(comp))

    sys.setrecursionlimit(max(sys.getrecursionlimit(), 10 * len(adj) + 100))
    for v in sorted(adj):
        if v not in index:
            visit(v)
    return sorted(comps)


def example_cycle(adj: dict[str, set[str]], component: Sequence[str]) -> list[str]:
    """One shortest cycle through the first member of a strongly connected component.

    Returns the cycle as a closed path ``[a, b, ..., a]``.
    """
    members = set(component)
    start = component[0]
    parent: dict[str, str] = {}
    frontier = [start]
    seen = {start}
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(adj.get(v, ())):
                if w not in members:
                    continue
                if w == start:
                    path = [v]
                    while path[-1] != start:
                        path.append(parent[path[-1]])
                    return [start, *reversed(path[:-1]), start]
                if w not in seen:
                    seen.add(w)
                    parent[w] = v
                    nxt.append(w)
        frontier = nxt
    return [start]


@dataclass
class Report:
    """What the checks found.

    Attributes
    ----------
    module_cycles, node_cycles : list of list of str
        Strongly connected components (more than one member) of the module and node graphs.
    upward : dict[tuple[str, str], list[Edge]]
        (lower node, higher node) → the imports that run back up the layer order.
    unlayered : list of str
        Nodes that appear in no layer.
    """

    module_cycles: list[list[str]]
    node_cycles: list[list[str]]
    upward: dict[tuple[str, str], list[Edge]]
    unlayered: list[str]

    @property
    def ok(self) -> bool:
        """True when there is no cycle, no upward arrow and no node outside the layers."""
        return not (self.module_cycles or self.node_cycles or self.upward or self.unlayered)


def check(graph: Graph, layers: Sequence[Sequence[str]] = LAYERS) -> Report:
    """Find the import cycles and the imports that run up the layer order.

    Parameters
    ----------
    graph : Graph
        From :func:`build_graph`.
    layers : sequence of sequences of node names
        From the bottom; a node may import nodes of its own layer or of lower ones.
    """
    level = {name: k for k, layer in enumerate(layers) for name in layer}
    nodes = graph.node_adjacency()
    upward = {
        (a, b): edges
        for (a, b), edges in sorted(graph.node_edges().items())
        if a in level and b in level and level[a] < level[b]
    }
    return Report(
        module_cycles=strongly_connected(graph.module_adjacency()),
        node_cycles=strongly_connected(nodes),
        upward=upward,
        unlayered=sorted(n for n in nodes if n not in level),
    )


def mermaid(graph: Graph, layers: Sequence[Sequence[str]] = LAYERS, report: Report | None = None) -> str:
    """Mermaid flowchart of the nodes, one subgraph per layer (top layer first), upward arrows in red.

    Each arrow is labelled with the number of import statements behind it.
    """
    report = report or check(graph, layers)
    present = set(graph.node_adjacency())

    def ident(name: str) -> str:
        return "n_" + name.strip("_")

    lines = ["flowchart TD"]
    for k in reversed(range(len(layers))):
        members = [n for n in layers[k] if n in present]
        if not members:
            continue
        lines.append(f"  subgraph L{k}[layer {k}]")
        lines += [f'    {ident(n)}["{n}"]' for n in members]
        lines.append("  end")
    lines += [f'  {ident(n)}["{n}"]:::unlayered' for n in report.unlayered]
    red = []
    for i, ((a, b), edges) in enumerate(sorted(graph.node_edges().items())):
        lines.append(f"  {ident(a)} -->|{len(edges)}| {ident(b)}")
        if (a, b) in report.upward:
            red.append(str(i))
    if red:
        lines.append(f"  linkStyle {','.join(red)} stroke:#d62728,stroke-width:2px")
    lines.append("  classDef unlayered stroke:#d62728,stroke-dasharray:4")
    return "\n".join(lines)


def text(graph: Graph, report: Report, modules: bool = False) -> str:
    """Plain-text listing: the arrows of each node (or module), then cycles and upward arrows."""
    out = []
    adj = graph.module_adjacency() if modules else graph.node_adjacency()
    out.append(f"# {'modules' if modules else 'nodes'} of {graph.package} and what each imports")
    for v in sorted(adj):
        out.append(f"{v} -> {', '.join(sorted(adj[v])) or '(nothing)'}")
    mod_adj, node_adj = graph.module_adjacency(), graph.node_adjacency()
    out.append(f"\n# module cycles: {len(report.module_cycles)}")
    for comp in report.module_cycles:
        out.append(f"{{{', '.join(comp)}}}  e.g. {' -> '.join(example_cycle(mod_adj, comp))}")
    out.append(f"\n# node cycles: {len(report.node_cycles)}")
    node_edges = graph.node_edges()
    for comp in report.node_cycles:
        cyc = example_cycle(node_adj, comp)
        out.append(f"{{{', '.join(comp)}}}  e.g. {' -> '.join(cyc)}")
        for a, b in zip(cyc, cyc[1:], strict=False):
            for e in node_edges[a, b]:
                out.append(f"    {a} -> {b}: {e.path}:{e.line} {e.source} imports {e.target} ({e.kind})")
    out.append(f"\n# upward arrows: {len(report.upward)}")
    for (a, b), edges in report.upward.items():
        out.append(f"{a} -> {b}")
        for e in edges:
            out.append(f"    {e.path}:{e.line} {e.source} imports {e.target} ({e.kind})")
    if report.unlayered:
        out.append(f"\n# nodes in no layer: {', '.join(report.unlayered)}")
    return "\n".join(out)


#: markers of the generated graph in docs/ARCHITECTURE.md
DOC_START, DOC_END = "<!-- import-graph:start -->", "<!-- import-graph:end -->"


def architecture_block(graph: Graph, report: Report | None = None) -> str:
    """The Markdown (a ```mermaid fence) that docs/ARCHITECTURE.md holds between its markers."""
    return "```mermaid\n" + mermaid(graph, report=report).rstrip("\n") + "\n```"


def update_document(doc: Path | str, graph: Graph, report: Report | None = None) -> bool:
    """Write the current graph between the markers of ``doc``; True if the text changed."""
    doc = Path(doc)
    text_now = doc.read_text(encoding="utf-8")
    start, end = text_now.index(DOC_START) + len(DOC_START), text_now.index(DOC_END)
    new = text_now[:start] + "\n" + architecture_block(graph, report) + "\n" + text_now[end:]
    if new != text_now:
        doc.write_text(new, encoding="utf-8")
    return new != text_now


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: print the graph and the findings; 1 if any cycle, upward arrow or unlayered node."""
    parser = argparse.ArgumentParser(
        prog="python -m granflow.devtools.graph", description=(__doc__ or "").split("\n")[0]
    )
    parser.add_argument(
        "package_dir",
        nargs="?",
        default=str(Path(__file__).resolve().parents[1]),
        help="directory of the package (default: the installed granflow)",
    )
    parser.add_argument("--mermaid", action="store_true", help="print a Mermaid flowchart of the nodes")
    parser.add_argument("--modules", action="store_true", help="list imports per module, not per node")
    parser.add_argument("--update-doc", metavar="MARKDOWN", default=None,
                        help="write the Mermaid graph between the import-graph markers of this file "
                             "(docs/ARCHITECTURE.md)")
    args = parser.parse_args(argv)
    graph = build_graph(args.package_dir)
    report = check(graph)
    if args.update_doc:
        changed = update_document(args.update_doc, graph, report)
        print(f"{args.update_doc}: {'updated' if changed else 'already current'}")
    elif args.mermaid:
        print(mermaid(graph, report=report))
    else:
        print(text(graph, report, modules=args.modules))
    return 0 if report.ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
