#!/bin/sh
# scripts/check-layering.sh OBJROOT TABLE — the module graph of the library
# from its object files, checked against the allowed edges.
#
# A module is a folder of src/ (OBJROOT/<module>/*.o).  Module A depends on
# module B when an object of A leaves undefined a global symbol that an
# object of B defines (nm).  TABLE (docs/LAYERING.txt) lists the allowed
# edges "A B", one a line ("A *": A may use every module, the CLI); an edge
# marked "known-cycle" is a recorded exception (docs/ROADMAP.md says how it
# goes away).  A module the table does not name at all (new in a branch) is
# taken as a top layer: its own uses are allowed (and printed, to be added
# to the table), a use of it by a module of the table is not.  Fails when
#  - the objects have an edge the table does not allow (a new dependency:
#    add it to the table only if it points down the layers), or
#  - the table's edges without the known-cycle ones are not acyclic.
# Prints the graph it found and every violation.
root=${1:?usage: check-layering.sh OBJROOT TABLE}
table=${2:?usage: check-layering.sh OBJROOT TABLE}
tmp=$(mktemp -d /tmp/slabtrack-layering-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
# nm -A: "path/<module>/file.o:address T symbol"; one nm call per kind
mod='{ f = $1; sub(/:[^:]*$/, "", f); n = split(f, p, "/"); m = p[n - 1] }'
{ nm -A --defined-only -g "$root"/*/*.o | awk "$mod"' NF == 3 {print "D", m, $3}'
  nm -A -u "$root"/*/*.o | awk "$mod"' {print "U", m, $NF}'; } > "$tmp/syms"
awk -v table="$table" '
    BEGIN {
        while ((getline line < table) > 0) {
            sub(/#.*/, "", line); n = split(line, w, " ")
            if (n < 2) continue
            named[w[1]]; if (w[2] != "*") named[w[2]]
            if (w[2] == "*") { any[w[1]] = 1; continue }
            allowed[w[1] " " w[2]] = 1
            if (w[3] == "known-cycle") known[w[1] " " w[2]] = 1
            else { out[w[1]] = out[w[1]] " " w[2]; nodes[w[1]]; nodes[w[2]] }
        }
    }
    $1 == "D" { def[$3] = $2; next }
    $1 == "U" { use[NR] = $2 " " $3 }
    END {
        for (i in use) {
            split(use[i], u, " ")
            if (!(u[2] in def) || def[u[2]] == u[1]) continue
            e = u[1] " " def[u[2]]
            if (!(e in edge)) edge[e] = u[2]
        }
        bad = 0
        for (e in edge) {
            split(e, ab, " ")
            tag = (e in known) ? "  (known cycle, to be removed)" : ""
            if (!(ab[1] in named)) tag = "  (module " ab[1] " is not in the table: a top layer; add the edge)"
            else if (!(e in allowed) && !(ab[1] in any)) { tag = "  NOT ALLOWED"; bad++ }
            print "edge " e " (via " edge[e] ")" tag | "sort"
        }
        close("sort")
        for (e in allowed) if (!(e in edge)) print "note: table edge " e " is not used any more"
        # the table without the known cycles must be a DAG (Kahn)
        for (a in nodes) indeg[a] += 0
        for (a in out) { n = split(out[a], w, " "); for (k = 1; k <= n; k++) indeg[w[k]]++ }
        left = 0; for (a in indeg) left++
        do {
            moved = 0
            for (a in indeg) if (indeg[a] == 0) {
                n = split(out[a], w, " "); for (k = 1; k <= n; k++) indeg[w[k]]--
                delete indeg[a]; left--; moved = 1
            }
        } while (moved)
        if (left > 0) {
            printf "FAIL: the allowed edges have a cycle through:"
            for (a in indeg) printf " %s", a
            print ""; bad++
        }
        if (bad) { print "FAIL: " bad " layering violation(s) (table " table ")"; exit 1 }
        print "layering: every edge allowed by " table ", the table is acyclic apart from the known cycles"
    }' "$tmp/syms"
