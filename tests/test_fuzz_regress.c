/* Every saved fuzz input (tests/fuzz/regress/<target>/) replayed through its reader on
 * every `make test`, under the sanitizers: a crash found once stays fixed. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "fuzz/harness.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef int (*FuzzFn)(const uint8_t *, size_t);

static int replay_dir(const char *dir, FuzzFn fn)
{
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.')
            continue;
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        FILE *f = fopen(path, "rb");
        if (!f)
            continue;
        static uint8_t buf[1 << 20];
        size_t k = fread(buf, 1, sizeof buf, f);
        fclose(f);
        fn(buf, k);
        n++;
    }
    closedir(d);
    return n;
}

#define REPLAY(name)                                                               \
    static void saved_##name##_inputs_do_not_crash(void **st)                      \
    {                                                                              \
        (void)st;                                                                  \
        int n = replay_dir("tests/fuzz/regress/" #name, fuzz_##name);               \
        printf("# %s: %d saved inputs replayed\n", #name, n);                      \
    }
REPLAY(line)
REPLAY(stock)
REPLAY(script)
REPLAY(log)
REPLAY(policy)
REPLAY(import)

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(saved_line_inputs_do_not_crash),   cmocka_unit_test(saved_stock_inputs_do_not_crash),
        cmocka_unit_test(saved_script_inputs_do_not_crash), cmocka_unit_test(saved_log_inputs_do_not_crash),
        cmocka_unit_test(saved_policy_inputs_do_not_crash), cmocka_unit_test(saved_import_inputs_do_not_crash),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", fuzz_scratch());
    if (system(cmd) != 0)
        return 1;
    return rc;
}
