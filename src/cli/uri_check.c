/* uri_check.c — see uri_check.h. */
#include "uri_check.h"

#include "../../scores/store.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static struct {
    int       argc;
    char    **argv;
    int       bad; /* 0 sound, 1 not (msg), 2 not and said */
    char      msg[1200];
    pthread_t thread;
    int       started;
} uc;

/* The first store URI of argv that is not sound: 1 with its message in uc.msg, else 0. */
static int first_bad(void)
{
    static const char *const keepers[] = {"run", "batch", "drive", "scores", "coach", "plot"};
    const char *env = getenv("ECODRIVE_DB");
    int uses_env = 0;
    for (size_t i = 0; i < sizeof keepers / sizeof keepers[0]; i++)
        uses_env |= strcmp(uc.argv[0], keepers[i]) == 0;
    for (int i = uses_env ? 0 : 1; i <= uc.argc; i++) {
        const char *u = i == 0 ? env : i < uc.argc ? uc.argv[i] : NULL;
        if (u && strncmp(u, "--", 2) == 0 && strchr(u, '='))
            u = strchr(u, '=') + 1;
        char why[512], pub[512];
        if (!u || !store_path_is_server(u) || store_uri_check(u, why, sizeof why) == 0)
            continue;
        if (store_server_name(u, pub, sizeof pub) < 0)
            snprintf(pub, sizeof pub, "postgresql://…");
        snprintf(uc.msg, sizeof uc.msg, "ecodrive %s: %s%s: bad store URI: %s (docs/store.md)\n", uc.argv[0],
                 i == 0 ? "$ECODRIVE_DB " : "", pub, why);
        return 1;
    }
    return 0;
}

static void *check_thread(void *arg)
{
    (void)arg;
    uc.bad = first_bad();
    return NULL;
}

void uri_check_start(int argc, char **argv, int later)
{
    uc.argc = argc;
    uc.argv = argv;
    uc.bad = 0;
    uc.started = later && pthread_create(&uc.thread, NULL, check_thread, NULL) == 0;
    if (!uc.started)
        uc.bad = first_bad();
}

int uri_check_ok(void)
{
    if (uc.started) {
        pthread_join(uc.thread, NULL);
        uc.started = 0;
    }
    if (uc.bad == 1) {
        fputs(uc.msg, stderr);
        uc.bad = 2;
    }
    return uc.bad == 0;
}
