/* src/cli/cli_moving.c — the header line that says which N and κ_max a
 * moving-formulation run used and whether the program chose them
 * (st_moving_choose; docs/MOVING.md, "Automatic N and κ_max"), shared by
 * force, power and response. */
#include <stdio.h>

#include "cli.h"

static const char *how(int is_auto) { return is_auto ? "auto" : "set"; }

void cli_moving_choice(FILE *fp, const st_case *c, double fmax, int parametric)
{
    st_moving_choice ch;
    st_moving_choose(c, fmax, &ch);
    fprintf(fp, "# moving formulation: solver.harmonics = %d (%s)",
            ch.harmonics, how(ch.harmonics_auto));
    if (c->solver.doppler)
        fprintf(fp, ", solver.kappa_max = %.4g rad/m (%s)", ch.kappa_max,
                how(ch.kappa_max_auto));
    if (parametric) {
        fprintf(fp, "; parametric lines: %d harmonics", ch.par_harmonics);
        if (c->solver.doppler)
            fprintf(fp, ", kappa_max = %.4g rad/m", ch.par_kappa_max);
        if (ch.lines_hz > 0.0)
            fprintf(fp, ", fastener lines converged to 1 %% up to %.4f Hz",
                    ch.lines_hz);
        if (ch.lines_capped)
            fprintf(fp, "; the fastener lines above, to %g Hz, are not "
                        "computed (the automatic choice stops at the first "
                        "three for cost; set solver.harmonics and "
                        "solver.kappa_max for more, docs/MOVING.md)", fmax);
    }
    fputc('\n', fp);
}
