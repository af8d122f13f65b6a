#!/bin/sh
# The seed's five models on PS (issue 26 item 4), from the shared data:
#
#   examples/ps_study.sh [OUT] [--overwrite]          (default OUT: ps-study-out)
#
# 1. scripts/make_gc5_12dof: GC5_12dof (PS's 12-DoF left knee grafted from DM.osim onto GC5 with
#    PS's own implant) and its passive flexion 0-90 deg, into examples/ps_12dof/.
# 2. COMAK IK of each trial's markers with the secondary coordinates coupled to knee_flex_l by the
#    passive-flexion functions (the side comes from the model): examples/ps_12dof/ik/<trial>_ik.mot.
# 3. myoknee study examples/ps_study.xml: SO 1-DoF, EMG-assisted 1-DoF calibrated on GC5.osim; SO
#    12-DoF (COMAK), EMG-assisted 12-DoF (EMG-assisted COMAK), uncalibrated and calibrated, on
#    GC5_12dof; ss1, ss3, ss8, ss9, ss11, calibrated on ss1 + ss3; scored against EMG, inverse-
#    dynamics moments and the in vivo total, medial and lateral force (ss1, ss3).
# Environment: MYOKNEE_DATA (the shared data; default ../shared/data beside the checkout),
# MYOKNEE (the tool; default build/myoknee).
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
data=${MYOKNEE_DATA:-$here/../shared/data}
tool=${MYOKNEE:-$here/build/myoknee}
out=ps-study-out
overwrite=
for a in "$@"; do
  case "$a" in
    --overwrite) overwrite=--overwrite ;;
    -*) echo "ps_study: unknown option $a" >&2; exit 2 ;;
    *) out=$a ;;
  esac
done
knee=$here/examples/ps_12dof
MYOKNEE_DATA=$data MYOKNEE=$tool "$here/scripts/make_gc5_12dof" "$knee" $overwrite
mkdir -p "$knee/ik"
for t in ss1 ss3 ss8 ss9 ss11; do
  "$tool" ik --model "$knee/GC5_12dof.osim" --markers "$data/ps/trc/PS_ngait_og_${t}.trc" \
    --secondary-functions "$knee/passive_flexion/GC5_12dof_secondary_coordinate_functions.xml" \
    --out "$knee/ik/${t}_ik.mot" $overwrite
done
"$tool" study "$here/examples/ps_study.xml" --root "$data" --out "$out"
