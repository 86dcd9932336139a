#!/bin/bash
# wave_stats.sh BIN DIR V: the buckled state of a 3D run at V volts from
# DIR/heightmap_<V>V.csv and DIR/apex.csv, one line of name=value:
#   E_J (enthalpy of the whole sheet), range_mm (height range),
#   per circle r = 4, 6, 8, 10, 12 mm about the footprint's centre:
#   n<r> (crests, prominence 20 um), a<r> (half crest-to-trough, mm),
#   c2_<r> and c4_<r> (|cos 2 theta| and |cos 4 theta| Fourier amplitudes of
#   the height on the circle, mm), x<r> (the hoop length the waves absorb:
#   the surface's length over the circle / 2 pi r - 1);
#   Kmed (median Gaussian curvature over 3 < r < 12 mm, 1/mm2, from
#   `demorph curvature`), Kneg (share of those nodes with K < 0), T8 and T10
#   (total curvature of the disks r < 8 and r < 10 mm).
set -u
BIN=$1 DIR=$2 V=$3
here=$(dirname "$0")
hm="$DIR/heightmap_${V}V.csv"
c=$(awk -F, 'NR > 1 {n++; x += $1; y += $2} END {printf "%.6f %.6f\n", x / n, y / n}' "$hm")
printf 'E_J=%s ' "$(awk -F, -v v="$V" 'NR > 1 && $1 == v {print $7}' "$DIR/apex.csv")"
printf 'range_mm=%s ' "$(awk -F, 'NR > 1 {if (NR == 2 || $3 > mx) mx = $3; if (NR == 2 || $3 < mn) mn = $3} END {printf "%.4f", mx - mn}' "$hm")"
for r in 4 6 8 10 12; do
  m=$(awk -F, -v cx="${c% *}" -v cy="${c#* }" -v r="$r" -v prom=0.02 -f "$here/circle_maxima.awk" "$hm")
  printf 'n%s=%s a%s=%s ' "$r" "${m%% *}" "$r" "$(echo "$m" | awk '{printf "%.4f", ($3 - $2) / 2}')"
  # Fourier amplitudes on the circle (bilinear samples, as circle_maxima)
  awk -F, -v cx="${c% *}" -v cy="${c#* }" -v r="$r" 'NR == 1 {next}
    {X[NR] = $1; Y[NR] = $2; Z[NR] = $3; if (NR == 2) {x0 = $1; y0 = $2} if ($1 < x0) x0 = $1; if ($2 < y0) y0 = $2
     if (NR == 3) h = $1 - X[2]}
    END {for (k = 2; k <= NR; k++) G[int((X[k] - x0) / h + 0.5) "," int((Y[k] - y0) / h + 0.5)] = Z[k]
      n = 720; for (s = 0; s < n; s++) {t = 2 * 3.14159265358979 * s / n; u = (cx + r * cos(t) - x0) / h; v = (cy + r * sin(t) - y0) / h
        i = int(u); j = int(v); fu = u - i; fv = v - j
        z = (1 - fu) * (1 - fv) * G[i "," j] + fu * (1 - fv) * G[(i + 1) "," j] + (1 - fu) * fv * G[i "," (j + 1)] + fu * fv * G[(i + 1) "," (j + 1)]
        c2 += z * cos(2 * t); s2 += z * sin(2 * t); c4 += z * cos(4 * t); s4 += z * sin(4 * t)
        if (s) len += sqrt((2 * 3.14159265358979 * r / n)^2 + (z - zl)^2); else z0 = z; zl = z}
      len += sqrt((2 * 3.14159265358979 * r / n)^2 + (z0 - zl)^2)
      printf "c2_%s=%.4f c4_%s=%.4f x%s=%.4f ", r, 2 * sqrt(c2 * c2 + s2 * s2) / n, r, 2 * sqrt(c4 * c4 + s4 * s4) / n, r, len / (2 * 3.14159265358979 * r) - 1}' "$hm"
done
k=$(mktemp -d)
# the total curvature (integral of K over the map's projection) of the disks
# r < 8 and r < 10 mm (T8, T10)
"$BIN" curvature "$hm" -plots 0 -output_dir "$k" > /dev/null 2>&1 || { echo "curvature failed"; exit 1; }
awk -F, -v cx="${c% *}" -v cy="${c#* }" 'NR > 1 && $4 == $4 {r = sqrt(($1 - cx)^2 + ($2 - cy)^2); if (r > 3 && r < 12) print $4}' "$k/curvature.csv" |
  sort -g | awk '{a[NR] = $1; n += $1 < 0} END {printf "Kmed=%.3e Kneg=%.2f ", a[int((NR + 1) / 2)], n / NR}'
awk -F, -v cx="${c% *}" -v cy="${c#* }" 'NR == 2 {x0 = $1} NR == 3 {h = $1 - x0} NR > 1 && $4 == $4 {r = sqrt(($1 - cx)^2 + ($2 - cy)^2); if (r < 8) t8 += $4; if (r < 10) t10 += $4}
  END {printf "T8=%.3f T10=%.3f\n", t8 * h * h, t10 * h * h}' "$k/curvature.csv"
rm -rf "$k"
