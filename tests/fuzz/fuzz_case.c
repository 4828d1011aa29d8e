/* tests/fuzz/fuzz_case.c — the case reader, with --set strings: the input
 * is a case file, optionally followed by a line "%%" and one --set string
 * a line. */
#include <string.h>

#include "slabtrack.h"
#include "fuzz_support.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    size_t cut = size;
    for (size_t i = 0; i + 3 <= size; i++)
        if ((i == 0 || data[i - 1] == '\n') && data[i] == '%' &&
            data[i + 1] == '%' && (i + 2 == size || data[i + 2] == '\n')) {
            cut = i;
            break;
        }
    const char *path = fuzz_file(data, cut);
    char *sets_text = NULL;
    const char *sets[16];
    size_t n_sets = 0;
    if (cut < size) {
        size_t len = size - cut - 2;
        sets_text = malloc(len + 1);
        memcpy(sets_text, data + cut + 2, len);
        sets_text[len] = '\0';
        for (char *s = strtok(sets_text, "\n"); s && n_sets < 16;
             s = strtok(NULL, "\n"))
            sets[n_sets++] = s;
    }
    st_case c;
    st_error err;
    st_case_load(path, sets, n_sets, &c, &err);
    free(sets_text);
    return 0;
}
