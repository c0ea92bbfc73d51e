/* libFuzzer target: a pending run's JSON (see harness.h). */
#include "harness.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t n)
{
    fuzz_pending(data, n);
    return 0;
}
