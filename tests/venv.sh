# Sourced by the checks that run a PyPI package: `python_venv DIR REQUIREMENT...` makes (once) a virtual
# environment at DIR, with python3-venv from apt when the machine's python3 lacks venv, and installs the
# requirements in it.
python_venv() {
    local dir=$1
    shift
    if [[ ! -x "$dir/bin/python" ]]; then
        if ! python3 -m venv "$dir"; then
            rm -rf "$dir"
            local sudo=()
            [ "$(id -u)" -eq 0 ] || sudo=(sudo)
            "${sudo[@]}" apt-get update -qq
            "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3 python3-venv
            python3 -m venv "$dir"
        fi
    fi
    "$dir/bin/pip" install --quiet --disable-pip-version-check "$@"
}
