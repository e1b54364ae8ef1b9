"""The spaces dgrl's envs need, for machines without gymnasium: the same constructor arguments
and attributes as ``gymnasium.spaces.Box`` / ``Dict`` / ``Discrete`` (``shape``, ``dtype``,
``low``, ``high``, ``n``, ``sample()``, ``contains()``, ``seed()``), so code written against
gymnasium runs."""

import numpy as np


class Box:
    def __init__(self, low, high, shape, dtype=np.float32, seed=None):
        self.shape = tuple(shape)
        self.dtype = np.dtype(dtype)
        self.low = np.full(self.shape, low, dtype=self.dtype)
        self.high = np.full(self.shape, high, dtype=self.dtype)
        self.np_random = np.random.default_rng(seed)

    def seed(self, seed=None):
        self.np_random = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        # unbounded components (the observations) draw N(0, 1), as gymnasium's Box does
        low, high = self.low.astype(np.float64), self.high.astype(np.float64)
        bounded = np.isfinite(low) & np.isfinite(high)
        x = self.np_random.standard_normal(self.shape)
        u = self.np_random.uniform(np.where(bounded, low, 0), np.where(bounded, high, 1))
        return np.where(bounded, u, x).astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


class Discrete:
    """{0, ..., n - 1}: the grid tasks' action indices."""

    def __init__(self, n, seed=None):
        self.n = int(n)
        self.shape = ()
        self.dtype = np.dtype(np.int64)
        self.np_random = np.random.default_rng(seed)

    def seed(self, seed=None):
        self.np_random = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        return np.int64(self.np_random.integers(self.n))

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == () and x == np.floor(x) and 0 <= int(x) < self.n

    def __repr__(self):
        return f"Discrete({self.n})"


class Dict:
    def __init__(self, spaces, seed=None):
        self.spaces = dict(spaces)
        if seed is not None:
            self.seed(seed)

    def __getitem__(self, key):
        return self.spaces[key]

    def keys(self):
        return self.spaces.keys()

    def seed(self, seed=None):
        for i, space in enumerate(self.spaces.values()):
            space.seed(None if seed is None else seed + i)
        return [seed]

    def sample(self):
        return {k: s.sample() for k, s in self.spaces.items()}

    def contains(self, x):
        return isinstance(x, dict) and x.keys() == self.spaces.keys() and all(
            s.contains(x[k]) for k, s in self.spaces.items())

    def __repr__(self):
        return "Dict(" + ", ".join(f"{k}: {s}" for k, s in self.spaces.items()) + ")"
