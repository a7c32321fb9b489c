/* fuzz/fuzz_csv.c -- libFuzzer harness; the work is fuzz_csv_one() in
 * fuzz/fuzz_targets.h, shared with tests/test_fuzz_regressions.c. */
#include <stdlib.h>

#include "fuzz_targets.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (fuzz_csv_one(data, size) != 0) abort();
    return 0;
}
