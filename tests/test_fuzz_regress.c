/* Every saved fuzz input (tests/fuzz/regress/<target>/) replayed through its reader on
 * every `make test`, under the sanitizers and with a time bound: a crash or hang found once
 * stays fixed, and the saved accept-/refuse- cases keep their verdict (README there). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "fuzz/harness.h"

#include <dirent.h>
#include <signal.h>
#include <unistd.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef int (*FuzzFn)(const uint8_t *, size_t);

/* An input that takes longer than this is a hang (valgrind runs ~50 times slower). */
static unsigned time_limit_s(void) { return getenv("ECODRIVE_VALGRIND") ? 300 : 20; }

static void on_alarm(int sig)
{
    (void)sig;
    static const char msg[] = "fuzz replay: an input took longer than the time limit (a hang)\n";
    if (write(2, msg, sizeof msg - 1) < 0) { /* nothing more to do */
    }
    _exit(1);
}

/* Replay every file of dir through fn.  A file's name says what the reader must do with it:
 * `accept-*` loads, `refuse-*` is refused with a FILE:LINE message, `crash-*` / others (saved by
 * libFuzzer) only must not crash, hang or refuse without a message.  Returns the count. */
static int replay_dir(const char *dir, FuzzFn fn)
{
    DIR *d = opendir(dir);
    if (!d)
        fail_msg("%s: missing (every reader keeps at least one saved input)", dir);
    int n = 0;
    struct dirent *e;
    signal(SIGALRM, on_alarm);
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.')
            continue;
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        FILE *f = fopen(path, "rb");
        if (!f)
            fail_msg("%s: cannot read", path);
        static uint8_t buf[1 << 20];
        size_t k = fread(buf, 1, sizeof buf, f);
        fclose(f);
        alarm(time_limit_s());
        int v = fn(buf, k);
        alarm(0);
        if (v < 0)
            fail_msg("%s: refused without a FILE:LINE message", path);
        if (!strncmp(e->d_name, "accept-", 7) && v != 1)
            fail_msg("%s: refused, expected to load", path);
        if (!strncmp(e->d_name, "refuse-", 7) && v != 0)
            fail_msg("%s: loaded, expected to be refused", path);
        n++;
    }
    closedir(d);
    if (n == 0)
        fail_msg("%s: no saved input", dir);
    return n;
}

#define REPLAY(name)                                                               \
    static void saved_##name##_inputs_are_judged_as_saved(void **st)               \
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
REPLAY(saved)
REPLAY(pending)

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(saved_line_inputs_are_judged_as_saved),   cmocka_unit_test(saved_stock_inputs_are_judged_as_saved),
        cmocka_unit_test(saved_script_inputs_are_judged_as_saved), cmocka_unit_test(saved_log_inputs_are_judged_as_saved),
        cmocka_unit_test(saved_policy_inputs_are_judged_as_saved), cmocka_unit_test(saved_import_inputs_are_judged_as_saved),
        cmocka_unit_test(saved_saved_inputs_are_judged_as_saved), cmocka_unit_test(saved_pending_inputs_are_judged_as_saved),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", fuzz_scratch());
    if (system(cmd) != 0)
        return 1;
    return rc;
}
