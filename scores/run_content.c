/* run_content.c — a stored run's line and stock as they are now (run_content.h). */
#include "run_content.h"

#include "store.h"

#include <string.h>

EdStatus run_content_load(RunSetup *rs, const char *line_id, const char *stock_id, EdError *err)
{
    setup_defaults(rs);
    rs->line_arg = line_id;
    rs->stock_arg = stock_id;
    return setup_load_err(rs, err);
}

int run_content_changed(const Line *line, const Stock *stock, const char *line_hash, const char *stock_hash,
                        char now_hex[17])
{
    char h[17];
    if (line) {
        text_hash_hex(line->hash, h);
        if (strcmp(h, line_hash) != 0) {
            memcpy(now_hex, h, sizeof h);
            return RUN_CONTENT_LINE;
        }
    }
    text_hash_hex(stock->hash, h);
    if (stock_hash[0] && strcmp(h, stock_hash) != 0) {
        memcpy(now_hex, h, sizeof h);
        return RUN_CONTENT_STOCK;
    }
    now_hex[0] = '\0';
    return RUN_CONTENT_SAME;
}
