/* src/cli/study_report.c — what a study's table is for (docs/STUDY.md). */
#include "study_cli.h"

int study_report(const study_run *r)
{
    (void)r;
    return 0;
}
