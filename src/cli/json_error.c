#define _GNU_SOURCE /* fopencookie */
#include "json_error.h"

#include <cjson/cJSON.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

static struct {
    int    on;
    FILE  *real; /* the original stderr */
    char   last[1024], cur[1024];
    size_t ncur;
    int    answered; /* the command printed its own JSON object for a nonzero exit */
} je;

void json_error_answered(void)
{
    je.answered = 1;
}

static ssize_t tee_write(void *c, const char *buf, size_t n)
{
    (void)c;
    size_t done = 0;
    while (done < n) {
        ssize_t k = write(STDERR_FILENO, buf + done, n - done);
        if (k <= 0)
            break;
        done += (size_t)k;
    }
    for (size_t i = 0; i < n; i++) {
        if (buf[i] == '\n') {
            if (je.ncur > 0) {
                je.cur[je.ncur] = '\0';
                memcpy(je.last, je.cur, je.ncur + 1);
            }
            je.ncur = 0;
        } else if (je.ncur < sizeof je.cur - 1) {
            je.cur[je.ncur++] = buf[i];
        }
    }
    return (ssize_t)n; /* stderr never fails the command */
}

void json_error_start(int argc, char **argv)
{
    int json = 0;
    for (int i = 1; i < argc && strcmp(argv[i], "--") != 0; i++)
        if (strcmp(argv[i], "--json") == 0)
            json = 1;
    if (!json)
        return;
    cookie_io_functions_t io = {NULL, tee_write, NULL, NULL};
    FILE *f = fopencookie(NULL, "w", io);
    if (!f)
        return;
    setvbuf(f, NULL, _IONBF, 0);
    je.real = stderr;
    je.on = 1;
    stderr = f;
}

int json_error_finish(int code)
{
    if (!je.on)
        return code;
    fflush(stderr);
    if (je.ncur > 0) { /* a last line without its newline */
        je.cur[je.ncur] = '\0';
        memcpy(je.last, je.cur, je.ncur + 1);
    }
    if (code != 0 && !je.answered) {
        const char *msg = je.last[0] ? je.last : "failed";
        /* the message as the loaders print it, without the program's own prefix */
        if (strncmp(msg, "ecodrive: ", 10) == 0)
            msg += 10;
        cJSON *o = cJSON_CreateObject();
        char *s = o && cJSON_AddStringToObject(o, "error", msg) ? cJSON_PrintUnformatted(o) : NULL;
        if (s)
            printf("%s\n", s);
        else
            printf("{\"error\":\"failed\"}\n");
        cJSON_free(s);
        cJSON_Delete(o);
        fflush(stdout);
    }
    FILE *f = stderr;
    stderr = je.real;
    fclose(f);
    je.on = 0;
    return code;
}
