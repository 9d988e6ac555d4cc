# Lists the functions of a disassembly (llvm-objdump -d -C) from which a panic can be reached:
# every function with a call path (bl, b, b.w, conditional branches, tail calls) to the panic
# handler `rust_begin_unwind`, except the panic machinery itself (core::panicking::*, the
# index/unwrap failure functions and the handler). Empty output = no panic path left.
/^[0-9a-f]+ <.*>:$/ {
  fn = $0
  sub(/^[0-9a-f]+ </, "", fn)
  sub(/>:$/, "", fn)
  next
}
/\tb[a-z.]*\t/ && /</ {
  t = $0
  sub(/^[^<]*</, "", t)
  sub(/>.*$/, "", t)
  sub(/\+0x[0-9a-f]+$/, "", t)
  if (t != fn && fn != "") edge[fn SUBSEP t] = 1
}
END {
  reach["__rustc::rust_begin_unwind"] = 1
  reach["rust_begin_unwind"] = 1
  do {
    grew = 0
    for (e in edge) {
      split(e, p, SUBSEP)
      if ((p[2] in reach) && !(p[1] in reach)) { reach[p[1]] = 1; grew = 1 }
    }
  } while (grew)
  for (f in reach) {
    if (f ~ /rust_begin_unwind|core::panicking::|core::slice::index::|slice_(start_|end_)?index_(len_|order_)?fail|core::option::(unwrap|expect)_failed|core::result::unwrap_failed|panic_bounds_check|panic_fmt/) continue
    print f
  }
}
