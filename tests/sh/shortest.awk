# every number token on stdin (one a line): is it the shortest text that reads back to its double?
function sig(s,   t) {
    t = s; sub(/^-/, "", t); sub(/[eE].*/, "", t); gsub(/\./, "", t); sub(/^0+/, "", t); sub(/0+$/, "", t)
    return length(t) ? length(t) : 1
}
{
    x = $1 + 0; full = sprintf("%.17g", x)
    for (p = 0; p <= 16; p++) { c = sprintf("%." p "e", x); if (sprintf("%.17g", c + 0) == full) break }
    # c has p+1 significant digits (%.Ne): the shortest is p + 1
    if (sig($1) != p + 1) { print "not shortest: " $1 " (" p + 1 " digits: " c ")"; bad++ }
}
END { exit bad > 0 }
