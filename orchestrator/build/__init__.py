"""Building the package's FMUs (pythonfmu, pythonfmu3, the host loader, the native C
builds) and validating them."""
from ..core.errors import ConfigurationError
from .fmu_build import PackageFmus
from .native_build import NativeFmus

#: Resolves the package's FMU type names (built on demand into the default folder) and
#: FMU files: give it to a :class:`~orchestrator.core.system.System` as ``resolver``.
package_fmus = PackageFmus()

#: The builds of our FMU types a run can use (``--build``); the first is the default.
BUILDS = ("python", "native")


def fmus_of_build(build: str) -> PackageFmus:
    """The resolver of our FMU types for ``build`` (one of :data:`BUILDS`): the pythonfmu
    builds (:data:`package_fmus`) or the native ones (a new :class:`NativeFmus`, which
    records what it resolved)."""
    if build == "python":
        return package_fmus
    if build == "native":
        return NativeFmus()
    raise ConfigurationError(f"build {build!r} is not one of: {', '.join(BUILDS)}")


__all__ = ["BUILDS", "NativeFmus", "PackageFmus", "fmus_of_build", "package_fmus"]
