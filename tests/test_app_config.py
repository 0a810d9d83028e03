"""The explorer page's server settings (voila.json), read as Voila reads them: a page that goes
away frees its kernel (issue 24 item 1), while the preheated pool stays."""
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_voila_culls_idle_disconnected_kernels_and_keeps_the_pool():
    cfg = json.loads((ROOT / "voila.json").read_text())
    cull = cfg["MappingKernelManager"]
    # a kernel with no page connected, idle for two minutes, is shut down; checked every 15 s
    assert 0 < cull["cull_idle_timeout"] <= 300
    assert 0 < cull["cull_interval"] <= cull["cull_idle_timeout"]
    # never the kernel of a page still open (a student reading), nor one computing
    assert cull["cull_connected"] is False and cull["cull_busy"] is False
    # the preheated kernel that makes the page show at once is kept (Voila exempts its pool)
    assert cfg["VoilaConfiguration"]["preheat_kernel"] is True
    assert cfg["VoilaConfiguration"]["default_pool_size"] >= 1


def test_the_kernel_manager_gives_a_kernel_out_of_the_pool_a_whole_timeout():
    """A kernel that sat in the pool longer than the timeout, handed to a page that has not yet
    connected, is not culled at the next check: its idle clock restarts when the culler first
    sees it outside the pool, and only a second check a timeout later may cull it."""
    import asyncio
    import datetime

    cfg = json.loads((ROOT / "voila.json").read_text())
    assert cfg["VoilaConfiguration"]["multi_kernel_manager_class"] == \
        "flexarm_lib._voila.PoolSafeKernelManager"
    from jupyter_server.services.kernels.kernelmanager import AsyncMappingKernelManager

    from flexarm_lib._voila import PoolSafeKernelManager
    culled = []

    async def base_cull(self, kernel_id):
        culled.append(kernel_id)

    class Kernel:
        last_activity = datetime.datetime(2000, 1, 1, tzinfo=datetime.timezone.utc)

    km = PoolSafeKernelManager.__new__(PoolSafeKernelManager)
    km._seen_outside_pool, km._kernels = set(), {"k": Kernel()}
    original = AsyncMappingKernelManager.cull_kernel_if_idle
    AsyncMappingKernelManager.cull_kernel_if_idle = base_cull
    try:
        asyncio.run(km.cull_kernel_if_idle("k"))          # first check: the clock restarts
        assert culled == [] and km._kernels["k"].last_activity.year > 2000
        asyncio.run(km.cull_kernel_if_idle("k"))          # later checks: the usual rule
        assert culled == ["k"]
    finally:
        AsyncMappingKernelManager.cull_kernel_if_idle = original
