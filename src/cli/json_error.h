/* json_error.h — with --json, a failing command also prints {"error": "FILE:LINE: message"}
 * on stdout (docs/formats.md's machine-readable output), its message staying on stderr as well.
 *
 * One place for every command: main() starts it when the command's arguments hold --json,
 * stderr is then a pass-through stream (unbuffered, written to fd 2 at once) that keeps the
 * last line written, and at the end a nonzero exit prints that line as the error object. */
#ifndef ED_CLI_JSON_ERROR_H
#define ED_CLI_JSON_ERROR_H

/* Start when argv[1..argc-1] (a command's arguments) holds --json (before a lone --). */
void json_error_start(int argc, char **argv);

/* With code nonzero and --json given: print the error object on stdout (unless
 * json_error_answered). Returns code. */
int json_error_finish(int code);

/* The command's JSON object on stdout already says why it exits nonzero (`scores check
 * --json`: {ok: false, problems}): no error object after it. */
void json_error_answered(void);

#endif
