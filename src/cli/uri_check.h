/* uri_check.h — every store URI a command is given, checked before it is used (main.c, cmd_scores.c). */
#ifndef ED_URI_CHECK_H
#define ED_URI_CHECK_H

/* Checks every store URI of the command argv[0] — an argument (--db URI, --db=URI, scores import
 * URI, export --to URI) or $ECODRIVE_DB for a command that keeps runs: a malformed one
 * (sslmode=bogus, %zz, an unknown service=, the database named twice) is a bad argument (exit
 * 2), never a server that cannot be reached (which keeps runs pending).  The check needs the
 * server's client library, which takes milliseconds to load (libpq and a dozen others): with
 * later (a command that loads its line and stock first, `scores`), it is made in a thread of its
 * own meanwhile, and uri_check_ok gives its verdict; otherwise now.  Then uri_check_ok says. */
void uri_check_start(int argc, char **argv, int later);

/* 1 when every URI is sound; 0 when one is not, its message printed on stderr (once; later
 * calls say 0 again).  Waits for the thread: call it before the store is opened, and before the
 * process ends. */
int uri_check_ok(void);

#endif
