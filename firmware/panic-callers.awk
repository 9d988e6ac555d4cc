# Lists the functions of a disassembly (llvm-objdump -d -C) that branch to a panic entry point
# (core::panicking::*, slice index failures, unwrap/expect failures).
/^[0-9a-f]+ <.*>:$/ { fn = $0; is_panic = (fn ~ /core::panicking::|slice_index_fail|slice_end_index|slice_start_index|unwrap_failed|expect_failed|panic_bounds/) }
/\tb(l|\.w)?\t/ && /<(core::panicking::|core::slice::index::|core::option::unwrap_failed|core::option::expect_failed|core::result::unwrap_failed)/ { if (!is_panic) print fn }
