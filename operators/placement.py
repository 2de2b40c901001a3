"""A surface as it stands in the world, read on the main thread: its world shape (the object's
stretch S applied) and the rigid motion Q, t that places that shape (matrix Q S + t)."""

import numpy as np


class Placed:
    """Conversions between the spaces of a read surface with `stretch` S, `rotation` Q and
    `translation` t: its local space, its world shape (S applied) and the world."""

    def from_local(self, positions):
        """Positions in the object's local space (k, 3) in its world shape."""
        return np.asarray(positions, dtype=np.float64).reshape(-1, 3) @ self.stretch.T

    def to_local(self, positions):
        return np.linalg.solve(self.stretch, np.asarray(positions, dtype=np.float64).reshape(-1, 3).T).T

    def from_world(self, positions):
        """World positions (k, 3) in the world shape (the rigid part of the placement undone)."""
        return (np.asarray(positions, dtype=np.float64).reshape(-1, 3) - self.translation) @ self.rotation

    def to_world(self, positions):
        return np.asarray(positions, dtype=np.float64).reshape(-1, 3) @ self.rotation.T + self.translation
