# Lists the functions of a disassembly (llvm-objdump -d -C) that branch to a panic entry point.
/^[0-9a-f]+ <.*>:$/ { fn = $0 }
/\tb(l|\.w)?\t.*<core::panicking::/ { if (fn !~ /core::panicking::/) print fn }
