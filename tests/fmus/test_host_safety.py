"""What a host sees when an FMU cannot import what it needs (here numpy, as where the host's
Python lacks the package's dependencies): fmi2Instantiate returns NULL with a logged
reason, and the host process carries on (no crash)."""
import subprocess
import sys
import textwrap

HOST = textwrap.dedent('''
    import importlib.abc, sys, tempfile
    import fmpy
    from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE,
                           fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                           fmi2CallbackLoggerTYPE, free)

    class Missing(importlib.abc.MetaPathFinder):
        """As if the package's dependencies were not installed where the host looks."""
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] == "numpy":
                raise ModuleNotFoundError(f"No module named {name!r}")
            return None

    path = sys.argv[1]
    md = fmpy.read_model_description(path)
    folder = tempfile.mkdtemp()
    fmpy.extract(path, folder)
    sys.meta_path.insert(0, Missing())  # fmpy has what it needs; the FMU finds no numpy
    for name in [m for m in sys.modules if m.split(".")[0] == "numpy"]:
        del sys.modules[name]
    slave = FMU2Slave(guid=md.guid, unzipDirectory=folder,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="host")
    messages = []
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(
        lambda env, name, status, category, text: messages.append((status, text.decode())))
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    try:
        slave.instantiate(callbacks=callbacks, loggingOn=True)
        print("INSTANTIATED")
    except Exception as error:
        print("NULL:", error)
    print("LOG:", " | ".join(text for status, text in messages))
    slave.freeLibrary()
    print("HOST STILL RUNNING")
''')


def test_missing_dependencies_give_a_null_instance_and_a_logged_reason(fmu_paths, tmp_path):
    script = tmp_path / "host.py"
    script.write_text(HOST)
    result = subprocess.run([sys.executable, str(script), str(fmu_paths["CompliantSurface"])],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert "NULL: Failed to instantiate model" in result.stdout
    assert "ModuleNotFoundError" in result.stdout and "numpy" in result.stdout
    assert "HOST STILL RUNNING" in result.stdout
