/* libFuzzer target: a saved cab run (see harness.h).  Seeds itself with a real save when its
 * corpus (the first directory argument) is empty. */
#include "harness.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    for (int i = 1; i < *argc; i++) {
        if ((*argv)[i][0] == '-')
            continue;
        uint8_t *seed;
        size_t n;
        char path[1024];
        snprintf(path, sizeof path, "%s/seed-demo.run", (*argv)[i]);
        FILE *f;
        if (fuzz_saved_seed(&seed, &n) == 0 && (f = fopen(path, "wb"))) {
            fwrite(seed, 1, n, f);
            fclose(f);
        }
        free(seed);
        break;
    }
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t n)
{
    fuzz_saved(data, n);
    return 0;
}
