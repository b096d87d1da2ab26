"""Which file of a configuration set each key: the origins a :class:`~.document.Document`
keeps for its messages."""

from __future__ import annotations


class Origins:
    """Which file set each key path (a tuple of its parts), kept as a tree of the parts, so that
    forgetting a table and every key in it costs the size of that table, not of the document."""

    __slots__ = ("_root",)

    def __init__(self) -> None:
        self._root: dict = {}  # part -> [origin or None, {part -> [...]}]

    def _node(self, parts: tuple, create: bool = False):
        children, node = self._root, None
        for p in parts:
            node = children.get(p)
            if node is None:
                if not create:
                    return None
                node = children[p] = [None, {}]
            children = node[1]
        return node

    def set(self, parts: tuple, origin: str) -> None:
        self._node(parts, True)[0] = origin

    def setdefault(self, parts: tuple, origin: str) -> None:
        node = self._node(parts, True)
        if node[0] is None:
            node[0] = origin

    def get(self, parts: tuple) -> str | None:
        node = self._node(parts)
        return None if node is None else node[0]

    def drop(self, parts: tuple) -> None:
        """Forget ``parts`` and every key path inside it."""
        parent = self._node(parts[:-1]) if len(parts) > 1 else [None, self._root]
        if parent is not None and parts:
            parent[1].pop(parts[-1], None)

    def under(self, parts: tuple) -> list[str]:
        """The files that set ``parts`` or a key path inside it."""
        node = self._node(parts) if parts else [None, self._root]
        out, stack = [], [node] if node is not None else []
        while stack:
            n = stack.pop()
            if n[0] is not None:
                out.append(n[0])
            stack.extend(n[1].values())
        return out

    def copy(self) -> "Origins":
        new = Origins()
        stack = [(self._root, new._root)]
        while stack:
            src, dst = stack.pop()
            for p, (origin, children) in src.items():
                dst[p] = [origin, {}]
                stack.append((children, dst[p][1]))
        return new
