# tests/lib/csv_close.awk — compare columns of two CSV files row by row:
#   awk -v cols="2:2,3:3" -v rtol=1e-8 -f csv_close.awk A.csv B.csv
# cols: pairs a:b (column a of A against column b of B, numbered from 1);
# '#' lines and the header are skipped.  Prints the largest relative
# difference |a − b| / max(|b|, tiny) and fails if it exceeds rtol or if
# the row counts differ.
BEGIN { FS = ","; n = split(cols, pair, ","); tiny = 1e-300 }
FNR == 1 { file++; row = 0 }
/^#/ || $1 ~ /[a-z]/ { next }
file == 1 { row++; for (i = 1; i <= n; i++) { split(pair[i], c, ":"); a[row, i] = $c[1] }
            na = row; next }
{
    row++; nb = row
    for (i = 1; i <= n; i++) {
        split(pair[i], c, ":")
        d = a[row, i] - $c[2]; if (d < 0) d = -d
        s = $c[2]; if (s < 0) s = -s; if (s < tiny) s = tiny
        if (d / s > worst) { worst = d / s; wrow = row; wcol = pair[i] }
    }
}
END {
    printf "  %d rows, largest relative difference %.3g (row %d, columns %s), tolerance %g\n",
           nb, worst, wrow, wcol, rtol
    exit !(na == nb && na > 0 && worst <= rtol)
}
