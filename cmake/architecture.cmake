# The architecture's link rules, checked at configure time (README "Where things are"): a library
# that must not depend on the simulator, or on ZeroMQ, is refused here if it links it, directly or
# through another library. tests/architecture_test.sh checks the include rules on the sources.

# chainlab_collect_links(TARGET OUT): every library TARGET links, directly or transitively.
function(chainlab_collect_links target out)
  set(seen ${${out}})
  get_target_property(links ${target} INTERFACE_LINK_LIBRARIES)
  get_target_property(private ${target} LINK_LIBRARIES)
  foreach(dep IN LISTS links private)
    if(dep AND NOT dep IN_LIST seen)
      list(APPEND seen ${dep})
      if(TARGET ${dep})
        chainlab_collect_links(${dep} seen)
      endif()
    endif()
  endforeach()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()

# chainlab_forbid_links(TARGET WHY LIB...): a configure error naming LIB and WHY if TARGET links LIB.
function(chainlab_forbid_links target why)
  set(links "")
  chainlab_collect_links(${target} links)
  foreach(forbidden IN LISTS ARGN)
    if(forbidden IN_LIST links)
      message(FATAL_ERROR "${target} links ${forbidden}: ${why}")
    endif()
  endforeach()
endfunction()

# chainlab_forbid_simulator(TARGET): TARGET links neither ODE nor the simulator's libraries.
function(chainlab_forbid_simulator target)
  chainlab_forbid_links(${target} "the campaign's side must not depend on the simulator"
                        PkgConfig::ODE chainlab_sim chainlab_worker)
endfunction()

# chainlab_forbid_network(TARGET): TARGET links neither ZeroMQ nor the master's library.
function(chainlab_forbid_network target)
  chainlab_forbid_links(${target} "it reads a campaign, it does not run one (no ZeroMQ, no master)"
                        cppzmq libzmq chainlab_master chainlab_proto chainlab_curve)
endfunction()
