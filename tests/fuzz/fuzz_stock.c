/* libFuzzer target: the stock reader (see harness.h). */
#include "harness.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t n)
{
    return fuzz_stock(data, n);
}
