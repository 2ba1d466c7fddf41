# Shared by tools/pil_bench.sh and tools/profile_m7.sh (sourced, run from the repository root).
# m7_run_scenario ELF SCENARIO[:RECEIVER] WORKDIR: truth-simulator log of scenarios/SCENARIO.toml,
# its PIL tape (fw_replay; the receiver: receivers/RECEIVER.toml, default the scenario's pair in
# suite.toml), then ELF under qemu-system-arm (mps2-an500, semihosting, -icount shift=0)
# in WORKDIR/run_SCENARIO; the console goes to console.txt there. Fails unless it says PIL_DONE.
# Prints the run directory.
m7_run_scenario() {
  local elf=$1 sc=${2%%:*} rx="" w=$3
  [[ "$2" == *:* ]] && rx="receivers/${2#*:}.toml"
  local tag=${2/:/_}
  mkdir -p "$w"
  build/host_sim/host_sim --scenario "scenarios/$sc.toml" --log "$w/$tag.lcmlog" --quiet
  build/tests/firmware/fw_replay "scenarios/$sc.toml" "$w/$tag.lcmlog" "$w/$tag" $rx > /dev/null
  sc=$tag
  local d="$w/run_$sc"
  rm -rf "$d"; mkdir -p "$d"; cp "$w/$sc.tape" "$d/pil.tape"
  (cd "$d" && timeout 300 qemu-system-arm -M mps2-an500 -cpu cortex-m7 -nographic -monitor none \
     -serial none -semihosting-config enable=on,target=native -icount shift=0 \
     -kernel "$OLDPWD/$elf") > "$d/console.txt" 2>&1
  if ! grep -q PIL_DONE "$d/console.txt"; then
    echo "m7_run_scenario: $sc did not finish under $elf" >&2
    cat "$d/console.txt" >&2
    return 1
  fi
  echo "$d"
}
