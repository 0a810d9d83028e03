"""The kernel manager of the explorer page (``voila.json``): Voila's, with culling that cannot
take a kernel from a page that is still loading.

With ``MappingKernelManager.cull_idle_timeout`` set, jupyter_server shuts down a kernel idle for
that long with no page connected (``cull_connected = false``), and Voila exempts the kernels of
its preheated pool. But a pool kernel keeps its idle clock from when it was heated: handed to a
page after sitting in the pool longer than the timeout, it could be culled at the next check,
before the page's browser has connected to it (about one page load in ten with a 15 s check
interval). Here a kernel's idle clock restarts the first time the culler sees it outside the
pool, so every page has a whole timeout to connect. Used only by Voila, never by the library.

Examples
--------
>>> from flexarm_lib._voila import PoolSafeKernelManager
>>> " ".join(PoolSafeKernelManager.cull_kernel_if_idle.__doc__.split()[:6])
'Cull an idle, disconnected kernel, but'
"""
from __future__ import annotations

from jupyter_server._tz import utcnow
from jupyter_server.services.kernels.kernelmanager import AsyncMappingKernelManager

__all__ = ["PoolSafeKernelManager"]


class PoolSafeKernelManager(AsyncMappingKernelManager):
    """jupyter_server's kernel manager with a grace period for kernels that left Voila's pool."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._seen_outside_pool: set[str] = set()

    async def cull_kernel_if_idle(self, kernel_id: str):
        """Cull an idle, disconnected kernel, but give one just out of the pool a whole timeout
        first. (Voila's own override returns before this for the kernels still in its pool.)"""
        kernel = self._kernels.get(kernel_id)
        if kernel is None:
            return None
        if kernel_id not in self._seen_outside_pool:
            self._seen_outside_pool.add(kernel_id)
            if hasattr(kernel, "last_activity"):
                kernel.last_activity = utcnow()         # the idle clock starts now
            return None
        return await super().cull_kernel_if_idle(kernel_id)

    async def shutdown_kernel(self, kernel_id: str, *args, **kwargs):
        self._seen_outside_pool.discard(kernel_id)
        return await super().shutdown_kernel(kernel_id, *args, **kwargs)
