// The built-in libraries of the ProbLog language, written in ProbLog:
// library(lists), library(apply), library(cut), library(collect) and the
// Prolog part of library(aggregate). A user definition of the same
// name/arity hides a library predicate.

#include <string>

namespace semap::logic {

const char* libraryText() {
  return R"PL(
member(X, [X|_]).
member(X, [_|T]) :- member(X, T).
append([], L, L).
append([H|T], L, [H|R]) :- append(T, L, R).
append([], []).
append([L|Ls], As) :- append(L, Ws, As), append(Ls, Ws).
prefix(P, L) :- append(P, _, L).
reverse(L, R) :- '$rev'(L, [], R).
'$rev'([], A, A).
'$rev'([X|T], A, R) :- '$rev'(T, [X|A], R).
nth0(I, L, X) :- integer(I), !, I >= 0, '$nth'(I, L, X).
nth0(I, L, X) :- var(I), '$nth_enum'(L, X, 0, I).
'$nth'(0, [X|_], X) :- !.
'$nth'(I, [_|T], X) :- I1 is I - 1, '$nth'(I1, T, X).
'$nth_enum'([X|_], X, B, B).
'$nth_enum'([_|T], X, B, I) :- B1 is B + 1, '$nth_enum'(T, X, B1, I).
nth1(I, L, X) :- integer(I), !, I0 is I - 1, nth0(I0, L, X).
nth1(I, L, X) :- var(I), nth0(I0, L, X), I is I0 + 1.
nth0(I, L, X, R) :- integer(I), !, I >= 0, '$nth_del'(I, L, X, R).
nth0(I, L, X, R) :- var(I), '$nth_del_enum'(L, X, R, 0, I).
'$nth_del'(0, [X|T], X, T) :- !.
'$nth_del'(I, [H|T], X, [H|R]) :- I1 is I - 1, '$nth_del'(I1, T, X, R).
'$nth_del_enum'([X|T], X, T, B, B).
'$nth_del_enum'([H|T], X, [H|R], B, I) :- B1 is B + 1, '$nth_del_enum'(T, X, R, B1, I).
nth1(I, L, X, R) :- integer(I), !, I0 is I - 1, nth0(I0, L, X, R).
nth1(I, L, X, R) :- var(I), nth0(I0, L, X, R), I is I0 + 1.
is_set(L) :- is_list(L), '$no_dup'(L).
'$no_dup'([]).
'$no_dup'([H|T]) :- \+ '$memq'(H, T), '$no_dup'(T).
subset([], _).
subset([H|T], L) :- memberchk(H, L), subset(T, L).
same_length([], []).
same_length([_|T1], [_|T2]) :- same_length(T1, T2).
proper_length(L, N) :- is_list(L), length(L, N).
atomic_list_concat(L, A) :- '$alc'(L, '', A).
atomic_list_concat(L, Sep, A) :- L = [H|T], !, '$alc_text'(H, A0), '$alc_sep'(T, Sep, A0, A).
atomic_list_concat([], _, '').
'$alc'([], A, A).
'$alc'([H|T], A0, A) :- '$alc_text'(H, X), atom_concat(A0, X, A1), '$alc'(T, A1, A).
'$alc_sep'([], _, A, A).
'$alc_sep'([H|T], Sep, A0, A) :- '$alc_text'(H, X), atom_concat(A0, Sep, A1), atom_concat(A1, X, A2),
    '$alc_sep'(T, Sep, A2, A).
'$alc_text'(X, X) :- atom(X), !.
'$alc_text'(X, A) :- number(X), !, atom_number(A, X).
'$alc_text'(X, A) :- string(X), atom_string(A, X).
last([X], X).
last([_|T], X) :- last(T, X).
select(X, [X|T], T).
select(X, [H|T], [H|R]) :- select(X, T, R).
selectchk(X, L, R) :- select(X, L, R), !.
select(X, [X|T], Y, [Y|T]).
select(X, [H|T], Y, [H|T2]) :- select(X, T, Y, T2).
subtract([], _, []).
subtract([H|T], L, R) :- memberchk(H, L), !, subtract(T, L, R).
subtract([H|T], L, [H|R]) :- subtract(T, L, R).
intersection([], _, []).
intersection([H|T], L, R) :- memberchk(H, L), !, R = [H|R1], intersection(T, L, R1).
intersection([_|T], L, R) :- intersection(T, L, R).
union([], L, L).
union([H|T], L, R) :- memberchk(H, L), !, union(T, L, R).
union([H|T], L, [H|R]) :- union(T, L, R).
delete([], _, []).
delete([H|T], X, R) :- H \= X, !, R = [H|R1], delete(T, X, R1).
delete([_|T], X, R) :- delete(T, X, R).
exclude(_, [], []).
exclude(P, [H|T], R) :- ( call(P, H) -> R = R1 ; R = [H|R1] ), exclude(P, T, R1).
include(_, [], []).
include(P, [H|T], R) :- ( call(P, H) -> R = [H|R1] ; R = R1 ), include(P, T, R1).
partition(_, [], [], []).
partition(P, [H|T], I, E) :- ( call(P, H) -> I = [H|I1], E = E1 ; I = I1, E = [H|E1] ), partition(P, T, I1, E1).
maplist(_, []).
maplist(G, [X|Xs]) :- call(G, X), maplist(G, Xs).
maplist(_, [], []).
maplist(G, [X|Xs], [Y|Ys]) :- call(G, X, Y), maplist(G, Xs, Ys).
maplist(_, [], [], []).
maplist(G, [X|Xs], [Y|Ys], [Z|Zs]) :- call(G, X, Y, Z), maplist(G, Xs, Ys, Zs).
maplist(_, [], [], [], []).
maplist(G, [X|Xs], [Y|Ys], [Z|Zs], [W|Ws]) :- call(G, X, Y, Z, W), maplist(G, Xs, Ys, Zs, Ws).
foldl(G, L, A0, A) :- '$foldl'(L, G, A0, A).
'$foldl'([], _, A, A).
'$foldl'([X|Xs], G, A0, A) :- call(G, X, A0, A1), '$foldl'(Xs, G, A1, A).
foldl(G, L1, L2, A0, A) :- '$foldl'(L1, L2, G, A0, A).
'$foldl'([], [], _, A, A).
'$foldl'([X|Xs], [Y|Ys], G, A0, A) :- call(G, X, Y, A0, A1), '$foldl'(Xs, Ys, G, A1, A).
convlist(_, [], []).
convlist(P, [A|S], [B|T]) :- call(P, A, B), convlist(P, S, T).
convlist(P, [A|S], T) :- \+ call(P, A, _), convlist(P, S, T).
partition(_, [], [], [], []).
partition(P, [X|R], S, T, U) :- call(P, X, O), '$partition5'(O, X, S, T, U, S1, T1, U1), partition(P, R, S1, T1, U1).
'$partition5'(<, X, [X|S], T, U, S, T, U).
'$partition5'(=, X, S, [X|T], U, S, T, U).
'$partition5'(>, X, S, T, [X|U], S, T, U).
foldl(G, L1, L2, L3, A0, A) :- '$foldl'(L1, L2, L3, G, A0, A).
'$foldl'([], [], [], _, A, A).
'$foldl'([X|Xs], [Y|Ys], [Z|Zs], G, A0, A) :- call(G, X, Y, Z, A0, A1), '$foldl'(Xs, Ys, Zs, G, A1, A).
foldl_noinit(_, [], []).
foldl_noinit(G, [X|Xs], A) :- foldl(G, Xs, X, A).
scanl(_, [], _, []).
scanl(G, [X|Xs], A0, [A|As]) :- call(G, X, A0, A), scanl(G, Xs, A, As).
scanl(_, [], [], _, []).
scanl(G, [X|Xs], [Y|Ys], A0, [A|As]) :- call(G, X, Y, A0, A), scanl(G, Xs, Ys, A, As).
str2lst(S, L) :- atom_chars(S, L).
lst2str(L, S) :- concat(L, S).
join(Sep, L, S) :- '$join_texts'(L, Ts), atomic_list_concat(Ts, Sep, S).
'$join_texts'([], []).
'$join_texts'([X|Xs], [T|Ts]) :- ( compound(X) -> term_to_atom(X, T) ; T = X ), '$join_texts'(Xs, Ts).
subsumes_term(G, S) :- \+ \+ (term_variables(S, V1), G = S, term_variables(V1, V2), V1 == V2).
numbervars(T, S, E) :- term_variables(T, Vs), '$numbervars'(Vs, S, E).
'$numbervars'([], E, E).
'$numbervars'(['$VAR'(N)|Vs], N, E) :- N1 is N + 1, '$numbervars'(Vs, N1, E).
max_list([H|T], M) :- '$max_list'(T, H, M).
'$max_list'([], M, M).
'$max_list'([H|T], M0, M) :- M1 is max(M0, H), '$max_list'(T, M1, M).
min_list([H|T], M) :- '$min_list'(T, H, M).
'$min_list'([], M, M).
'$min_list'([H|T], M0, M) :- M1 is min(M0, H), '$min_list'(T, M1, M).
max_member(M, [H|T]) :- '$max_member'(T, H, M).
'$max_member'([], M, M).
'$max_member'([H|T], M0, M) :- ( H @> M0 -> M1 = H ; M1 = M0 ), '$max_member'(T, M1, M).
min_member(M, [H|T]) :- '$min_member'(T, H, M).
'$min_member'([], M, M).
'$min_member'([H|T], M0, M) :- ( H @< M0 -> M1 = H ; M1 = M0 ), '$min_member'(T, M1, M).
list_to_set(L, S) :- '$lts'(L, [], S).
'$lts'([], _, []).
'$lts'([H|T], Seen, R) :- ( '$memq'(H, Seen) -> R = R1 ; R = [H|R1] ), '$lts'(T, [H|Seen], R1).
'$memq'(X, [Y|T]) :- ( X == Y -> true ; '$memq'(X, T) ).
permutation([], []).
permutation(L, [H|T]) :- select(H, L, R), permutation(R, T).
flatten(L, F) :- '$flat'(L, [], F0), !, F = F0.
'$flat'(V, T, [V|T]) :- var(V), !.
'$flat'([], T, T) :- !.
'$flat'([H|Rest], T, F) :- !, '$flat'(H, F1, F), '$flat'(Rest, T, F1).
'$flat'(A, T, [A|T]).
nextto(X, Y, [X,Y|_]).
nextto(X, Y, [_|T]) :- nextto(X, Y, T).
make_list(0, _, []) :- !.
make_list(N, X, [X|T]) :- N > 0, N1 is N - 1, make_list(N1, X, T).
zip([], [], []).
zip([X|Xs], [Y|Ys], [(X,Y)|T]) :- zip(Xs, Ys, T).
unzip(L, Xs, Ys) :- zip(Xs, Ys, L).
select_uniform(ID, Values, Value, Rest) :- length(Values, N), N > 0, W is 1 / N, make_list(N, W, Ws),
    select_weighted(ID, Ws, Values, Value, Rest).
select_weighted(ID, WV, V, R) :- '$unzip_wv'(WV, Ws, Vs), select_weighted(ID, Ws, Vs, V, R).
'$unzip_wv'([], [], []).
'$unzip_wv'([(W,V)|T], [W|Ws], [V|Vs]) :- !, '$unzip_wv'(T, Ws, Vs).
'$unzip_wv'([W-V|T], [W|Ws], [V|Vs]) :- '$unzip_wv'(T, Ws, Vs).

cut(Call) :- cut(Call, _).
cut(Call, Index) :- Call =.. [P|Args], RCall =.. [P, Index|Args], all(Index, clause(RCall, _), List),
    sort(List, Sorted), '$cut'(RCall, Index, Sorted).
'$cut'(RCall, Index, [Index|_]) :- call(RCall).
'$cut'(RCall, Index, [V|Rest]) :- \+ (V = Index, call(RCall)), '$cut'(RCall, Index, Rest).

'=>'(CB, GB/Coll) :- !, Coll =.. [P|Args], atom_concat(collect_, P, NP), C =.. [NP, CB, GB|Args], call(C).
'=>'(CB, Coll) :- Coll =.. [P|Args], atom_concat(collect_, P, NP), C =.. [NP, CB, none|Args], call(C).
collect_list(CB, GB, Y, R) :- findall(GB-Y, CB, L), '$groups'(L, GB, R).
'$groups'(L, none, R) :- !, '$values'(L, R).
'$groups'(L, G, R) :- '$keys'(L, Ks), sort(Ks, Gs), member(G, Gs), '$values_of'(L, G, R).
'$values'([], []).
'$values'([_-V|T], [V|R]) :- '$values'(T, R).
'$keys'([], []).
'$keys'([K-_|T], [K|R]) :- '$keys'(T, R).
'$values_of'([], _, []).
'$values_of'([K-V|T], G, R) :- ( K == G -> R = [V|R1] ; R = R1 ), '$values_of'(T, G, R1).

aggregate_all(count, G, C) :- !, findall(x, G, L), length(L, C).
aggregate_all(sum(E), G, S) :- !, findall(E, G, L), sum_list(L, S).
aggregate_all(max(E), G, M) :- !, findall(E, G, L), L \= [], max_list(L, M).
aggregate_all(min(E), G, M) :- !, findall(E, G, L), L \= [], min_list(L, M).
aggregate_all(bag(E), G, L) :- !, findall(E, G, L).
aggregate_all(set(E), G, S) :- findall(E, G, L), sort(L, S).
)PL";
}

}  // namespace semap::logic
