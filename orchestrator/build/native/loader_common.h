/*
 * What the FMI 2.0 and 3.0 loaders of manipulator-cosim share (see fmi2_loader.c for the
 * why): outside a Python process, load the libpython named in the FMU's resources
 * (mcosim_host.txt: the libpython path, then the PYTHONPATH the FMU needs) globally and set
 * PYTHONPATH unless the host set one; then load pythonfmu's library, which sits next to
 * the loader as <id>_pythonfmu.so.
 */
#ifndef MCOSIM_LOADER_COMMON_H
#define MCOSIM_LOADER_COMMON_H
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define EXPORT __attribute__((visibility("default")))

/* pythonfmu 0.7.0 and pythonfmu3 0.3.4 keep their interpreter state in a static
 * std::shared_ptr that a library destructor resets (finalizePythonInterpreter). Their
 * library is never unloaded (it has STB_GNU_UNIQUE symbols), so both run at process exit:
 * the pointer's own static destructor first, freeing the state, then the reset, which
 * releases the freed block again (valgrind: an invalid read in finalizePythonInterpreter;
 * now and then glibc aborts with "corrupted double-linked list"). An exit handler
 * registered after the library is loaded runs before that library's static destructors,
 * so the loader resets the pointer there, while it is still alive; the destructors then
 * find it empty. The loader stays loaded until exit so that its handler is still there. */
static void (*mcosim_pythonfmu_finalize)(void);

static void mcosim_finalize_at_exit(void) { mcosim_pythonfmu_finalize(); }

static void mcosim_finalize_first(void *library, const char *self) {
    if (mcosim_pythonfmu_finalize != NULL) return;
    mcosim_pythonfmu_finalize = (void (*)(void))dlsym(library, "finalizePythonInterpreter");
    if (mcosim_pythonfmu_finalize == NULL) return;
    dlopen(self, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
    atexit(mcosim_finalize_at_exit);
}

/* Loads what the FMU needs; returns pythonfmu's library, or NULL with the reason in
 * ``why``. ``folder`` is the FMU's resources folder, ``self`` any symbol of the loader. */
static void *mcosim_load(const char *folder, void *self, char *why, size_t size) {
    char file[4300], libpython[4096] = "", pythonpath[16384] = "";
    if (dlsym(RTLD_DEFAULT, "Py_IsInitialized") == NULL) {  /* not a Python host */
        snprintf(file, sizeof file, "%s/mcosim_host.txt", folder);
        FILE *host = fopen(file, "r");
        if (host == NULL || fgets(libpython, sizeof libpython, host) == NULL) {
            if (host) fclose(host);
            snprintf(why, size, "cannot read the libpython location: %s", file);
            return NULL;
        }
        if (fgets(pythonpath, sizeof pythonpath, host) == NULL) pythonpath[0] = '\0';
        fclose(host);
        libpython[strcspn(libpython, "\r\n")] = '\0';
        pythonpath[strcspn(pythonpath, "\r\n")] = '\0';
        if (dlopen(libpython, RTLD_NOW | RTLD_GLOBAL) == NULL) {
            snprintf(why, size, "cannot load libpython: %s (this FMU runs Python: install "
                     "the Python it was built with, or rebuild it with yours)", dlerror());
            return NULL;
        }
        if (pythonpath[0] != '\0') setenv("PYTHONPATH", pythonpath, 0);
    }
    Dl_info info;
    if (!dladdr(self, &info) || info.dli_fname == NULL) {
        snprintf(why, size, "cannot locate the FMU's library");
        return NULL;
    }
    snprintf(file, sizeof file, "%s", info.dli_fname);
    char *dot = strrchr(file, '.');
    if (dot != NULL) *dot = '\0';
    strncat(file, "_pythonfmu.so", sizeof file - strlen(file) - 1);
    void *library = dlopen(file, RTLD_NOW | RTLD_LOCAL);
    if (library == NULL) snprintf(why, size, "cannot load pythonfmu's library: %s", dlerror());
    else mcosim_finalize_first(library, info.dli_fname);
    return library;
}
#endif
