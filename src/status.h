/* status.h — what a command, or a step of one, came to.
 *
 * One convention for every command (src/cli/cmd_*.c) and the setup they share
 * (src/setup.c): a step returns ED_GO_ON when the command goes on, anything else
 * ends it.  src/cli/main.c alone turns a command's status into the process's exit
 * code (docs/formats.md, README "Exit codes"): done 0, failed (bad data) 1, bad usage 2, not
 * stored 3, ended by signal n 128 + n.
 */
#ifndef ED_STATUS_H
#define ED_STATUS_H

typedef enum EdStatus {
    ED_GO_ON = -1,     /* parsed / loaded / written: the command goes on */
    ED_DONE = 0,       /* finished, or --help printed */
    ED_FAILED = 1,     /* bad data (FILE:LINE: printed), or the work could not be done (why printed) */
    ED_BAD_USAGE = 2,  /* bad arguments: one line printed */
    ED_NOT_STORED = 3, /* the run ran, the score store could not take it: it is kept pending */
    ED_SIGNALLED = 128 /* + n: ended by signal n (the cab's Ctrl-C), exit 128 + n as a shell does */
} EdStatus;

#endif
