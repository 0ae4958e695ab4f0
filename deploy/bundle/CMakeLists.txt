# deploy/bundle: the relocatable bundle's launcher (bin/chainlab of the tarball that make-bundle.sh
# makes; deploy/bundle/README.md). Linked statically: it runs where no loader is installed.
add_executable(chainlab-launcher launcher.cc)
target_link_options(chainlab-launcher PRIVATE -static)
