# Groups the symbols of `llvm-nm --size-sort --radix=d -S -C ELF` (code and read-only data)
# by what they serve, and prints bytes per group, largest first, with the group's largest
# symbols. The first matching rule wins; OUTLINED_FUNCTION_* (the machine outliner's shared
# tails) are their own group. A symbol counts once however many names it has at its address
# (aliases); names without a size (labels, entry points inside a function) do not count. Usage: llvm-nm ... | awk -f size-groups.awk
function group(n) {
  if (n ~ /^OUTLINED_FUNCTION/) return "outlined tails (shared by all)"
  if (n ~ /frame::(encode|decode|crc32c|cobs)|firmware_link::(ser|de)::|serde|postcard/) return "frames: postcard/COBS/CRC, (de)serialisers"
  if (n ~ /trig::|soft64/) return "sin/cos: libm's kernels, their f64 in soft64"
  if (n ~ /Device\$LT\$C\$GT\$::sample|Renderer\$LT\$R\$GT\$::render|velocity::VelocityFilter\$LT\$R\$GT\$::step|wall::|wave::DelayLine\$LT\$R\$C\$_\$GT\$::(push|set)|two_link::|brake::|kinematics::|tdpa::/) return "control step (both devices)"
  if (n ~ /Config::new|check_in_order|error::positive|VelocityFilter\$LT\$R\$GT\$::new|filter_pole|num::sqrtf|new_state|new_saturating|DelayLine.*clear|reset/) return "parameter validation and set-up"
  if (n ~ /Device\$LT\$C\$GT\$::|firmware_link/) return "request handler, watchdog, safe state"
  if (n ~ /wtdr_firmware|Reset|Handler|HardFault|SysTick|USART1|__INTERRUPTS|__EXCEPTIONS|__RESET_VECTOR|main$|NonMaskableInt|DefaultPreInit/) return "board, main loop, vectors, fault path"
  if (n ~ /^(__aeabi_mem|compiler_builtins::mem|memcpy|memset|memclr)/) return "memcpy/memset (struct moves)"
  if (n ~ /^__aeabi_|^compiler_builtins|^__/) return "compiler builtins (64-bit shifts)"
  return "other"
}
$3 ~ /^[tTrRdD]$/ && $2 > 0 && !seen[$1]++ {
  n = $4
  for (i = 5; i <= NF; i++) n = n " " $i
  sub(/::h[0-9a-f]+$/, "", n)
  g = group(n)
  size[g] += $2
  total += $2
  if ($2 > top1[g]) { top3[g] = top2[g]; t3[g] = n2[g]; top2[g] = top1[g]; n2[g] = n1[g]; top1[g] = $2; n1[g] = n }
  else if ($2 > top2[g]) { top3[g] = top2[g]; t3[g] = n2[g]; top2[g] = $2; n2[g] = n }
}
function short(n) { gsub(/\$LT\$/, "<", n); gsub(/\$GT\$/, ">", n); gsub(/\$C\$/, ",", n); gsub(/\$u20\$/, " ", n); return substr(n, 1, 60) }
END {
  for (g in size) if (size[g] > 0) printf "%6d %s\t%s %d; %s %d\n", size[g], g, short(n1[g]), top1[g], short(n2[g]), top2[g] | "sort -rn"
  close("sort -rn")
  printf "%6d total (the image adds alignment padding and unsized symbols)\n", total
}
