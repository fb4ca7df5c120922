# roachlab_io: devices the services talk to: serial ports (termios), pseudo-terminals, UDP.
add_library(roachlab_io STATIC src/serial_port.cpp src/custom_baud.cpp src/pseudo_terminal.cpp
                               src/udp_socket.cpp)
add_library(roachlab::io ALIAS roachlab_io)
target_include_directories(roachlab_io PUBLIC include)
target_link_libraries(roachlab_io PRIVATE roachlab_warnings)
