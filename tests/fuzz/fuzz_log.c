/* libFuzzer target: the log reader (see harness.h). */
#include "harness.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t n)
{
    fuzz_log(data, n); /* its verdict is for the regression replay; libFuzzer wants 0 */
    return 0;
}
