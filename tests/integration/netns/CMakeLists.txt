# tests/integration/netns: a small campaign across network namespaces (master and two workers on a
# bridge, a link cut mid-run). Needs root and `ip netns`; otherwise it exits 77 and ctest skips it.
add_test(NAME integration.netns_campaign COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns_campaign_test.sh $<TARGET_FILE:chainlab>)
set_tests_properties(integration.netns_campaign PROPERTIES LABELS "integration;slow" SKIP_RETURN_CODE 77 TIMEOUT 400)
# Verification by machines across namespaces: a liar with one key on two connections, the lone-liar
# sequence, a third machine deciding (docs/verification.md): ~1 min.
add_test(NAME integration.netns_verification
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns_verification_test.sh $<TARGET_FILE:chainlab> $<TARGET_FILE:hostile_worker>)
set_tests_properties(integration.netns_verification PROPERTIES LABELS "integration;slow" SKIP_RETURN_CODE 77 TIMEOUT 400)
# A machine alone confirms nothing (scheduler.confirm_machines): the liar first, one remote machine
# waiting 30 s, confirm_machines = 1 and auto with local workers only (docs/verification.md): ~2 min.
add_test(NAME integration.netns_confirm
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns_confirm_test.sh $<TARGET_FILE:chainlab> $<TARGET_FILE:hostile_worker>)
set_tests_properties(integration.netns_confirm PROPERTIES LABELS "integration;slow" SKIP_RETURN_CODE 77 TIMEOUT 500)
