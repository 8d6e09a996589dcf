"""The 3D view (viser): a small public surface over scene3d and its pure geometry."""

from gcs.views.scene3d import Scene3D

__all__ = ["Scene3D"]
