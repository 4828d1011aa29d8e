/* src/api/struct_sizes.c — sizeof of the public structs, by name, for
 * foreign-function callers (the Python package's ctypes mirrors check
 * theirs against these at import, so a struct changed in include/ without
 * its mirror fails loudly instead of corrupting memory). */
#include <string.h>

#include "slabtrack.h"
#include "slabtrack_power.h"
#include "slabtrack_study.h"
#include "slabtrack_timedomain.h"

size_t st_struct_size(const char *name)
{
    static const struct {
        const char *name;
        size_t size;
    } sizes[] = {
        {"st_error", sizeof(st_error)},
        {"st_case", sizeof(st_case)},
        {"st_point", sizeof(st_point)},
        {"st_wheel_input", sizeof(st_wheel_input)},
        {"st_power_opts", sizeof(st_power_opts)},
        {"st_power_spectra", sizeof(st_power_spectra)},
        {"st_cm_opts", sizeof(st_cm_opts)},
        {"st_modes_opts", sizeof(st_modes_opts)},
        {"st_modes", sizeof(st_modes)},
        {"st_moving_spectra_opts", sizeof(st_moving_spectra_opts)},
        {"st_moving_spectra", sizeof(st_moving_spectra)},
        {"st_study_opts", sizeof(st_study_opts)},
        {"st_design_metrics", sizeof(st_design_metrics)},
        {"st_td_opts", sizeof(st_td_opts)},
        {"st_td_result", sizeof(st_td_result)},
        {"st_moving_memory", sizeof(st_moving_memory)},
    };
    for (size_t i = 0; name && i < sizeof sizes / sizeof sizes[0]; i++)
        if (strcmp(name, sizes[i].name) == 0)
            return sizes[i].size;
    return 0;
}
