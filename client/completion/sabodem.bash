# bash completion for sabodem (installed as share/bash-completion/completions/sabodem)
_sabodem() {
  local cur prev words cword
  if declare -F _init_completion > /dev/null; then
    _init_completion || return
  else
    cur=${COMP_WORDS[COMP_CWORD]}
    prev=${COMP_WORDS[COMP_CWORD-1]}
    words=("${COMP_WORDS[@]}")
    cword=$COMP_CWORD
  fi
  local commands="run submit watch status list cancel resume delete fetch health validate sweep schema view help"
  local globals="--server --data-dir --token-file --tls-ca --output --plain --help --version"
  local topics="exit-codes environment results cases"
  case $prev in
    --output) mapfile -t COMPREPLY < <(compgen -W "text json" -- "$cur"); return ;;
    --on-interrupt) mapfile -t COMPREPLY < <(compgen -W "ask cancel detach" -- "$cur"); return ;;
    --data-dir | --out) mapfile -t COMPREPLY < <(compgen -d -- "$cur"); return ;;
    --token-file | --tls-ca) mapfile -t COMPREPLY < <(compgen -f -- "$cur"); return ;;
    --file) mapfile -t COMPREPLY < <(compgen -f -X '!*.json' -- "$cur"; compgen -d -- "$cur"); return ;;
    --server | --request-id | --vary | --attach) return ;;
  esac
  # the subcommand: the first word that is not an option or an option's value
  local i command=""
  for ((i = 1; i < cword; i++)); do
    case ${words[i]} in
      --server | --data-dir | --token-file | --tls-ca | --output | --out | --request-id | --on-interrupt | --vary | --file | --attach) ((i++)) ;;
      -*) ;;
      *) command=${words[i]}; break ;;
    esac
  done
  if [ -z "$command" ]; then
    if [[ $cur == -* ]]; then
      mapfile -t COMPREPLY < <(compgen -W "$globals" -- "$cur")
    else
      mapfile -t COMPREPLY < <(compgen -W "$commands" -- "$cur")
    fi
    return
  fi
  local options=$globals
  case $command in
    run) options+=" --out --request-id --on-interrupt" ;;
    submit) options+=" --request-id" ;;
    sweep) options+=" --vary --zip --file --attach --out --request-id --dry-run --on-interrupt" ;;
    resume | fetch) options+=" --out" ;;
    help) options+=" --man" ;;
  esac
  if [[ $cur == -* ]]; then
    mapfile -t COMPREPLY < <(compgen -W "$options" -- "$cur")
    return
  fi
  case $command in
    run | submit | validate | sweep)  # case files
      mapfile -t COMPREPLY < <(compgen -f -X '!*.json' -- "$cur"; compgen -d -- "$cur") ;;
    view) mapfile -t COMPREPLY < <(compgen -d -- "$cur") ;;  # a results folder
    help) mapfile -t COMPREPLY < <(compgen -W "$topics $commands" -- "$cur") ;;
  esac
}
complete -F _sabodem sabodem
