# The experiment scripts' runs (sourced): `out` is the results folder, `jointd` the binary. A run
# whose report exists is not run again, so an interrupted plan resumes where it stopped.
run() {  # name, config, duration (s)
  [[ -s "$out/$1.json" ]] && return 0
  nice -n 5 "$jointd" --config "$2" --lockstep --duration "$3" --log-level "${LOG_LEVEL:-warn}" \
    --report "$out/$1.json" >"$out/$1.log" 2>&1 || echo "run $1 failed (see $out/$1.log)" >&2
}

config() {  # name, YAML body; writes $out/configs/<name>.yaml, prints its path
  printf '%s\n' "$2" >"$out/configs/$1.yaml"
  echo "$out/configs/$1.yaml"
}
