"""The contact-mode lattice: modes, partial order (sub-/super-faces), samples, adjacency."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_CHAR = {1: "+", 0: "0", -1: "-"}


@dataclass(frozen=True)
class ModeLattice:
    """All contact modes of a scene and their face order (section 4.3.2, "Face Lattice").

    ``separating[m, i]``: contact i separates in mode m; ``tangent[m, i]`` (k signs) is the
    tangent sign vector of a contacting contact (zeros when separating); ``samples[m]`` is a
    generalized velocity realising mode m; ``dims[m]`` the dimension of its velocity set.
    Mode u is a sub-face of v (u <= v) when u lies in the closure of v: every contact separating
    in u separates in v, and a contact contacting in both has tangent signs u_t in {0, v_t}.
    """

    separating: np.ndarray
    tangent: np.ndarray
    samples: np.ndarray
    dims: np.ndarray

    def __len__(self) -> int:
        return int(self.separating.shape[0])

    @property
    def n_contacts(self) -> int:
        return int(self.separating.shape[1])

    @property
    def tangent_planes(self) -> int:
        return int(self.tangent.shape[2])

    def tokens(self, m: int) -> list[str]:
        """Mode m as per-contact tokens, e.g. ['0+-', '+', '000', '+']."""
        out = []
        for i in range(self.n_contacts):
            if self.separating[m, i]:
                out.append("+")
            else:
                out.append("0" + "".join(_CHAR[int(s)] for s in self.tangent[m, i]))
        return out

    def mode_list(self) -> list[list[str]]:
        """All modes as token lists, in the lattice's order."""
        return [self.tokens(m) for m in range(len(self))]

    def index(self, tokens: list[str]) -> int:
        """Index of the mode with these tokens; ValueError if it is not a mode."""
        sep, tan = _parse(tokens, self.n_contacts, self.tangent_planes)
        hit = np.flatnonzero(
            np.all(self.separating == sep, axis=1) & np.all(self.tangent == tan, axis=(1, 2))
        )
        if hit.size == 0:
            raise ValueError(f"{tokens} is not a feasible contact mode")
        return int(hit[0])

    def cs_modes(self) -> np.ndarray:
        """The distinct contacting/separating patterns (True = separating), sorted."""
        return np.unique(self.separating, axis=0)

    def _below(self, v: int) -> np.ndarray:
        """Mask of modes u <= v."""
        sep_ok = np.all(~self.separating | self.separating[v][None, :], axis=1)
        tan = (self.tangent == 0) | (self.tangent == self.tangent[v][None])
        both = ~self.separating & ~self.separating[v][None, :]
        tan_ok = np.all(~both[:, :, None] | tan, axis=(1, 2))
        return sep_ok & tan_ok

    def _above(self, u: int) -> np.ndarray:
        """Mask of modes v >= u."""
        sep_ok = np.all(self.separating | ~self.separating[u][None, :], axis=1)
        tan = (self.tangent[u][None] == 0) | (self.tangent == self.tangent[u][None])
        both = ~self.separating & ~self.separating[u][None, :]
        tan_ok = np.all(~both[:, :, None] | tan, axis=(1, 2))
        return sep_ok & tan_ok

    def is_subface(self, u: int, v: int) -> bool:
        """True when mode u lies in the closure of mode v (u <= v)."""
        return bool(self._below(v)[u])

    def subfaces(self, v: int, immediate: bool = False) -> np.ndarray:
        """Indices of the modes strictly below v (immediate: one dimension lower)."""
        mask = self._below(v)
        mask[v] = False
        if immediate:
            mask &= self.dims == self.dims[v] - 1
        return np.flatnonzero(mask)

    def superfaces(self, u: int, immediate: bool = False) -> np.ndarray:
        """Indices of the modes strictly above u (immediate: one dimension higher)."""
        mask = self._above(u)
        mask[u] = False
        if immediate:
            mask &= self.dims == self.dims[u] + 1
        return np.flatnonzero(mask)

    def adjacent(self, m: int) -> np.ndarray:
        """Modes adjacent to m in the Hasse diagram (immediate sub- and super-faces)."""
        return np.union1d(self.subfaces(m, True), self.superfaces(m, True))

    def cover_edges(self) -> np.ndarray:
        """All Hasse-diagram edges (lower, upper) of the mode lattice."""
        edges = [(int(u), v) for v in range(len(self)) for u in self.subfaces(v, True)]
        return np.array(edges, dtype=np.int64).reshape(-1, 2)


def _parse(tokens: list[str], n: int, k: int) -> tuple[np.ndarray, np.ndarray]:
    if len(tokens) != n:
        raise ValueError(f"expected {n} tokens, got {len(tokens)}")
    sep = np.zeros(n, dtype=bool)
    tan = np.zeros((n, k), dtype=np.int8)
    inv = {"+": 1, "0": 0, "-": -1}
    for i, tok in enumerate(tokens):
        if tok == "+":
            sep[i] = True
        elif len(tok) == k + 1 and tok[0] == "0" and all(c in inv for c in tok[1:]):
            tan[i] = [inv[c] for c in tok[1:]]
        else:
            raise ValueError(f"bad mode token {tok!r} for contact {i}")
    return sep, tan
