#!/usr/bin/awk -f
# asa: interpret ASA/FORTRAN carriage control, as POSIX `asa` does
# (https://pubs.opengroup.org/onlinepubs/9799919799/utilities/asa.html).
# Debian has no `asa` command, so umbra's CI uses this filter instead; its
# own cases are in tests/clients.rs (asa_filter_follows_posix).
#
# The first character of each input line is the control character, the
# rest is printed:
#   ' '  single spacing: the line goes on the next line
#   '0'  double spacing: one blank line (a <newline>) first
#   '1'  new page: a form feed first
#   '+'  overprint: the previous line's <newline> becomes a carriage
#        return, so the line is printed over the previous one; '+' on the
#        first line acts as ' '
#   any other character (and an empty line) acts as ' '
# Every printed line ends with <newline> unless the next line overprints
# it. Usage: awk -f ci/asa.awk [FILE...]
{
    c = substr($0, 1, 1)
    rest = substr($0, 2)
    if (NR > 1) {
        if (c == "+") {
            printf "\r"
        } else {
            printf "\n"
        }
    }
    if (c == "0") {
        printf "\n"
    } else if (c == "1") {
        printf "\f"
    }
    printf "%s", rest
}
END {
    if (NR > 0) {
        printf "\n"
    }
}
