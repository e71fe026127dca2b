"""The system's graph, from the FMUs' declared output dependencies (ModelStructure/Outputs).

* ``propagation_order``: the order in which outputs are passed on at a communication point (direct
  feedthrough first), with algebraic loops found as strongly connected components, to be iterated;
* ``stepping_order``: the Gauss-Seidel stepping order: a component that reads another's states
  (outputs without direct feedthrough) steps after it.

The functions read a System's ``components`` (their ``output_dependencies`` and ``order``) and
``connections``; they change nothing.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class LoopGroup:
    """Outputs that depend on each other within a communication point (an algebraic loop)."""

    outputs: list  # [(component, output)]


def output_graph(system):
    """Nodes: connected outputs. Edge a -> b if a feeds an input that b depends on directly."""
    deps = {name: comp.output_dependencies() for name, comp in system.components.items()}
    nodes = sorted({(c.src, c.output) for c in system.connections},
                   key=lambda n: (system.components[n[0]].order, n[1]))
    edges = {n: [] for n in nodes}
    for c in system.connections:
        for node in nodes:
            comp, output = node
            if comp != c.dst:
                continue
            needs = deps[comp].get(output, ())
            if needs is None or c.input in needs:
                edges[(c.src, c.output)].append(node)
    return nodes, edges


def strongly_connected(nodes, edges) -> list[list]:
    """Tarjan's algorithm; components come out in reverse topological order."""
    index, low, on_stack, stack, result = {}, {}, set(), [], []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                group.append(w)
                if w == v:
                    break
            result.append(group)

    for v in nodes:
        if v not in index:
            visit(v)
    return result


def propagation_order(system) -> list:
    """The order outputs are passed on at a communication point: direct feedthrough first, each
    algebraic loop (a strongly connected group of outputs) as one LoopGroup to iterate."""
    nodes, edges = output_graph(system)
    order = []
    rank = {n: i for i, n in enumerate(nodes)}
    for group in reversed(strongly_connected(nodes, edges)):
        group.sort(key=rank.get)
        if len(group) == 1 and group[0] not in edges[group[0]]:
            order.append(group[0])
        else:
            order.append(LoopGroup(group))
    return order


def stepping_order(system) -> list[str]:
    """Kahn's algorithm on 'reads my states' edges, declaration order breaking ties and cycles."""
    deps = {name: comp.output_dependencies() for name, comp in system.components.items()}
    after = {name: set() for name in system.components}  # name -> components that must step first
    for c in system.connections:
        if c.src != c.dst and deps[c.src].get(c.output) == ():
            after[c.dst].add(c.src)
    remaining = sorted(system.components, key=lambda n: system.components[n].order)
    order = []
    while remaining:
        ready = [n for n in remaining if not (after[n] & set(remaining))]
        pick = ready[0] if ready else remaining[0]  # a cycle of states: keep declaration order
        order.append(pick)
        remaining.remove(pick)
    return order
